target_sources(navspace PRIVATE ${CMAKE_CURRENT_LIST_DIR}/vertical.cpp ${CMAKE_CURRENT_LIST_DIR}/body_frame.cpp)
