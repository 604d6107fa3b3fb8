target_sources(navspace PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/atomic_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bal.cpp
  ${CMAKE_CURRENT_LIST_DIR}/colmap.cpp
  ${CMAKE_CURRENT_LIST_DIR}/map_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/path_order.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pcd.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pcd_writer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ply.cpp
  ${CMAKE_CURRENT_LIST_DIR}/text.cpp
  ${CMAKE_CURRENT_LIST_DIR}/text_formats.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trajectory_reader.cpp)
