target_sources(navspace PRIVATE ${CMAKE_CURRENT_LIST_DIR}/map_files.cpp
                                ${CMAKE_CURRENT_LIST_DIR}/map_folder.cpp
                                ${CMAKE_CURRENT_LIST_DIR}/export.cpp)
