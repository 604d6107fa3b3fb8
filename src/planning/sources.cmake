target_sources(navspace PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/region_index.cpp
  ${CMAKE_CURRENT_LIST_DIR}/region_graph.cpp)
