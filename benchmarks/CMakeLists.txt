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
