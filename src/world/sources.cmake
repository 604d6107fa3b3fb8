target_sources(navspace_sim PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/ground_truth.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ground_truth_json.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scene_generator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/square_loop_world.cpp
  ${CMAKE_CURRENT_LIST_DIR}/synthetic_world.cpp
  ${CMAKE_CURRENT_LIST_DIR}/two_loops_world.cpp)
