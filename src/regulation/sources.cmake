target_sources(navspace_dense PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/regulation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/refinement.cpp)
