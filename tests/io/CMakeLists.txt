navspace_add_test(io_readers_test
  map_reader_test.cpp
  trajectory_reader_test.cpp
  path_order_test.cpp)
navspace_add_test(io_writers_test
  ply_test.cpp
  atomic_file_test.cpp)
navspace_add_test(io_real_data_test real_data_test.cpp)

