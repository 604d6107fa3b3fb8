find_package(benchmark REQUIRED)

add_executable(bench_inflation inflation_bench.cpp)
target_link_libraries(bench_inflation PRIVATE navspace::navspace navspace::sim benchmark::benchmark)
target_include_directories(bench_inflation PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(bench_inflation PRIVATE
  NAVSPACE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

if(TARGET navspace::reference)
  add_executable(bench_mvie mvie_bench.cpp)
  target_link_libraries(bench_mvie PRIVATE navspace::reference benchmark::benchmark)
  target_include_directories(bench_mvie PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()

if(TARGET navspace::ompl AND TARGET navspace::fcl)
  add_executable(bench_planning planning_bench.cpp)
  target_link_libraries(bench_planning PRIVATE navspace::ompl navspace::fcl navspace::sim benchmark::benchmark)
  target_compile_definitions(bench_planning PRIVATE
    NAVSPACE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endif()

if(TARGET navspace::ompl AND TARGET navspace::fcl AND TARGET navspace::trajectory)
  # Planning against OctoMap + FCL + OMPL, in OMPL's benchmark log format (README, "Planning
  # benchmark"); its quick mode is a test.
  find_package(CLI11 REQUIRED)
  add_executable(navspace_planning_benchmark planning/planning_benchmark.cpp)
  target_link_libraries(navspace_planning_benchmark PRIVATE navspace::ompl navspace::fcl
                        navspace::trajectory navspace::sim CLI11::CLI11)
  target_compile_definitions(navspace_planning_benchmark PRIVATE
    NAVSPACE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  if(NAVSPACE_BUILD_TESTS)
    # The quick mode, its logs through ompl_benchmark_statistics, and the check of the folder.
    set(_run ${CMAKE_CURRENT_BINARY_DIR}/planning_quick)
    add_test(NAME planning_benchmark.quick
             COMMAND bash -c "rm -rf '${_run}' && '${PROJECT_SOURCE_DIR}/scripts/planning-benchmark' --quick --out '${_run}' && /usr/bin/python3 '${CMAKE_CURRENT_SOURCE_DIR}/planning/check.py' '${_run}'")
    set_tests_properties(planning_benchmark.quick PROPERTIES
      ENVIRONMENT "NAVSPACE_BUILD_DIR=${CMAKE_BINARY_DIR}" TIMEOUT 300)
  endif()
endif()

add_executable(bench_dense dense_bench.cpp)
target_link_libraries(bench_dense PRIVATE navspace::navspace navspace::sim navspace::dense benchmark::benchmark)
target_compile_definitions(bench_dense PRIVATE
  NAVSPACE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

add_executable(bench_carving carving_bench.cpp)
target_link_libraries(bench_carving PRIVATE navspace::navspace navspace::sim benchmark::benchmark)

if(TARGET navspace::trajectory)
  add_executable(bench_corridor corridor_bench.cpp)
  target_link_libraries(bench_corridor PRIVATE navspace::trajectory benchmark::benchmark)
endif()
