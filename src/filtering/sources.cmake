target_sources(navspace PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/filters.cpp
  ${CMAKE_CURRENT_LIST_DIR}/grid_nearest.cpp
  ${CMAKE_CURRENT_LIST_DIR}/statistical_outlier.cpp)
