target_sources(navspace PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/adjacency.cpp
  ${CMAKE_CURRENT_LIST_DIR}/height_limits.cpp
  ${CMAKE_CURRENT_LIST_DIR}/incremental_builder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/options.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pipeline.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scale.cpp
  ${CMAKE_CURRENT_LIST_DIR}/seed_problem.cpp
  ${CMAKE_CURRENT_LIST_DIR}/solve_seeds.cpp)
