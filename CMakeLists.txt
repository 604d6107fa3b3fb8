cmake_minimum_required(VERSION 3.16)
# C is enabled as well as CXX: PCL's config pulls VTK, whose config needs MPI's C target.
project(navspace VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Navigable free space from sparse noisy SLAM map points")

# Tests and examples by default only where navspace is the top-level project (not inside another
# project's add_subdirectory or FetchContent); benchmarks only on request (scripts/test asks).
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(_navspace_top ON)
else()
  set(_navspace_top OFF)
endif()
option(NAVSPACE_BUILD_TESTS "Build the GoogleTest suite" ${_navspace_top})
option(NAVSPACE_BUILD_EXAMPLES "Build the examples" ${_navspace_top})
option(NAVSPACE_BUILD_BENCHMARKS "Build the Google Benchmark suite" OFF)
option(NAVSPACE_BUILD_PLANNERS "Build planners/ (OMPL, FCL) and reference/ (Ipopt)" ON)
option(NAVSPACE_BUILD_CLI "Build the navspace command line tool (needs CLI11)" ON)
option(NAVSPACE_BUILD_PYTHON "Build the navspace Python module (pybind11; scripts/test turns it on)" OFF)
option(BUILD_SHARED_LIBS "Build the navspace libraries shared" ON)
# Fuzzing (libFuzzer, needs Clang: CXX=clang++-16) and sanitizers; see "Fuzzing and sanitizers" in
# the README. Without NAVSPACE_BUILD_FUZZERS the fuzz targets still build, as replay programs
# that the test suite runs over the kept corpus and every past crash.
option(NAVSPACE_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (Clang only)" OFF)
set(NAVSPACE_SANITIZE "" CACHE STRING
    "Sanitizers for every target: empty, 'address,undefined' or 'thread'")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NAVSPACE_SANITIZE)
  if(NOT NAVSPACE_SANITIZE MATCHES "^(address,undefined|undefined,address|address|undefined|thread)$")
    message(FATAL_ERROR "NAVSPACE_SANITIZE='${NAVSPACE_SANITIZE}': use 'address,undefined' or 'thread'")
  endif()
  # Every finding stops the program (a test fails), frames kept for readable reports.
  add_compile_options(-fsanitize=${NAVSPACE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  if(NAVSPACE_SANITIZE MATCHES "address")
    # Under ASan, Eigen stops trusting glibc's 16-byte aligned malloc and switches to its own
    # aligned allocator (the pointer kept in front of each block). PCL, OMPL and FCL are not
    # rebuilt: a block their inlined Eigen code allocates would be freed by ours and the other way
    # round (heap-buffer-overflow in VectorXf's destructor, "free on address not malloc()-ed" for
    # a PointCloud). Keep the allocator the libraries were built with.
    add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
  add_link_options(-fsanitize=${NAVSPACE_SANITIZE})
endif()
if(NAVSPACE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "NAVSPACE_BUILD_FUZZERS needs Clang (libFuzzer): configure with CC=clang-16 CXX=clang++-16")
  endif()
  # Coverage for libFuzzer in everything the targets call; the targets link the fuzzer driver.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Installed programs and libraries find navspace's libraries beside them (RUNPATH), without
# LD_LIBRARY_PATH; a path given by the user wins.
if(NOT DEFINED CMAKE_INSTALL_RPATH)
  set(CMAKE_INSTALL_RPATH "$ORIGIN;$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()

# Public dependency: Eigen only. Everything else is private to the implementation.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(CGAL REQUIRED)
# Header-only Boost: Graph (A* over the region graph).
find_package(Boost 1.71 REQUIRED)
# pcl_io only for the test that keeps PCL's PCD reader as the reference for ours.
set(_navspace_pcl_components common kdtree search filters sample_consensus surface)
if(NAVSPACE_BUILD_TESTS)
  list(APPEND _navspace_pcl_components io)
endif()
find_package(PCL 1.10 REQUIRED COMPONENTS ${_navspace_pcl_components})
# The PCL libraries each navspace library links: the core's load without VTK, the dense ones'
# (surface) with it.
set(NAVSPACE_PCL_CORE_LIBRARIES pcl_common pcl_kdtree pcl_search pcl_filters)
set(NAVSPACE_PCL_DENSE_LIBRARIES pcl_common pcl_kdtree pcl_search pcl_filters pcl_surface)

# navspace_load_pcl_first(TARGET): for a program of this build that loads both navspace::dense
# and OMPL (the CLI's commands, tests of both). Debian builds PCL with AVX and OMPL without; both
# export the same Eigen template instances, and whichever library loads first serves both. PCL's
# surface code crashes in OMPL's instances, so PCL must load first: its libraries go ahead of
# every other on the program's link line, kept even where nothing references them directly.
# Call it before any other target_link_libraries for TARGET. It is never part of an exported
# target (a consumer that links navspace::dense and navspace::ompl does the same: README,
# "Using the package").
function(navspace_load_pcl_first target)
  set(files)
  foreach(lib ${NAVSPACE_PCL_DENSE_LIBRARIES})
    list(APPEND files "$<TARGET_LINKER_FILE:${lib}>")
  endforeach()
  target_link_libraries(${target} PRIVATE "-Wl,--no-as-needed" ${files} "-Wl,--as-needed")
endfunction()

if(NAVSPACE_BUILD_TESTS OR NAVSPACE_BUILD_EXAMPLES)
  enable_testing()
endif()
if(NAVSPACE_BUILD_TESTS)
  include(cmake/NavspaceTesting.cmake)
endif()

add_subdirectory(src)
if(NAVSPACE_BUILD_PLANNERS)
  include(cmake/NavspaceIntegration.cmake)
  add_subdirectory(planners)
  add_subdirectory(reference)
endif()
if(NAVSPACE_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  add_subdirectory(src/cli)
endif()
if(NAVSPACE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(NAVSPACE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(NAVSPACE_BUILD_TESTS OR NAVSPACE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(NAVSPACE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(NAVSPACE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# ---- Installation and package config -------------------------------------------------------
install(DIRECTORY include/navspace DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT navspaceTargets NAMESPACE navspace::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/navspace)
# What the config must find again in a consumer: Eigen always; OMPL (its types are in
# navspace::ompl's headers) where the planners are built; for static libraries the private
# dependencies the linker needs.
if(BUILD_SHARED_LIBS)
  set(NAVSPACE_STATIC_LIBS OFF)
else()
  set(NAVSPACE_STATIC_LIBS ON)
endif()
set(NAVSPACE_WITH_OMPL ${NAVSPACE_BUILD_PLANNERS})
install(FILES cmake/navspaceOmplTarget.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/navspace)
configure_package_config_file(cmake/navspaceConfig.cmake.in
        ${CMAKE_CURRENT_BINARY_DIR}/navspaceConfig.cmake
        INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/navspace)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/navspaceConfigVersion.cmake
        COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/navspaceConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/navspaceConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/navspace)
