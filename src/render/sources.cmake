target_sources(navspace PRIVATE ${CMAKE_CURRENT_LIST_DIR}/top_view.cpp)
target_sources(navspace_dense PRIVATE ${CMAKE_CURRENT_LIST_DIR}/dense_panels.cpp)
