navspace_add_test(io_readers_test
  map_reader_test.cpp
  trajectory_reader_test.cpp
  path_order_test.cpp)
navspace_add_test(io_writers_test
  ply_test.cpp
  atomic_file_test.cpp)
navspace_add_test(io_real_data_test real_data_test.cpp)

# PCL's writer is the reference for the PCD reader (navspace itself reads PCD without PCL).
navspace_add_test(io_pcd_reference_test pcd_reference_test.cpp)
target_include_directories(io_pcd_reference_test PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(io_pcd_reference_test PRIVATE pcl_common pcl_io)
