target_sources(navspace PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/seeds.cpp)
