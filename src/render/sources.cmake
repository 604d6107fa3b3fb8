target_sources(navspace PRIVATE ${CMAKE_CURRENT_LIST_DIR}/top_view.cpp
                                ${CMAKE_CURRENT_LIST_DIR}/profile.cpp)
target_sources(navspace_dense PRIVATE ${CMAKE_CURRENT_LIST_DIR}/dense_panels.cpp)
