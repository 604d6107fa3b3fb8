navspace_add_test(world_test ground_truth_test.cpp synthetic_world_test.cpp
  two_loops_world_test.cpp)
