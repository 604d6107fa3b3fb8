navspace_add_test(io_readers_test
  map_reader_test.cpp
  trajectory_reader_test.cpp
  path_order_test.cpp)
navspace_add_test(io_writers_test
  ply_test.cpp
  atomic_file_test.cpp)
navspace_add_test(io_real_data_test real_data_test.cpp)

# gtest_discover_tests registers each case under its own name (PlyReader.*, AtomicFile.*, ...);
# these whole-executable entries make `ctest -R io_` select the io/ stage (about 0.5 s).
foreach(t io_readers_test io_writers_test io_real_data_test)
  add_test(NAME ${t} COMMAND ${t})
endforeach()
