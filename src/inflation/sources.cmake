target_sources(navspace PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/iris.cpp
  ${CMAKE_CURRENT_LIST_DIR}/builder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/height_limits.cpp
  ${CMAKE_CURRENT_LIST_DIR}/incremental_builder.cpp)
