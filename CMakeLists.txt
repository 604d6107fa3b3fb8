cmake_minimum_required(VERSION 3.16)
# C is enabled as well as CXX: PCL's config pulls VTK, whose config needs MPI's C target.
project(navspace VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Navigable free space from sparse noisy SLAM map points")

option(NAVSPACE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NAVSPACE_BUILD_EXAMPLES "Build the examples" ON)
option(NAVSPACE_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(NAVSPACE_BUILD_PLANNERS "Build planners/ (Ipopt, OMPL, FCL integrations)" ON)
option(BUILD_SHARED_LIBS "Build navspace as a shared library" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Public dependency: Eigen only. Everything else is private to the implementation.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(CGAL REQUIRED)
find_package(octomap REQUIRED)
# Header-only Boost: Graph (A* over the region graph).
find_package(Boost 1.71 REQUIRED)
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search filters io sample_consensus surface)
# The PCL libraries navspace links. Debian builds PCL with AVX and OMPL without; both export the
# same Eigen template instances, and whichever loads first serves both. PCL's must win (PCL's
# code crashes in OMPL's), so navspace::ompl puts these first among its consumers' libraries.
set(NAVSPACE_PCL_LIBRARIES pcl_common pcl_kdtree pcl_search pcl_filters pcl_io pcl_sample_consensus
    pcl_surface)

if(NAVSPACE_BUILD_TESTS OR NAVSPACE_BUILD_EXAMPLES)
  enable_testing()
endif()
if(NAVSPACE_BUILD_TESTS)
  include(cmake/NavspaceTesting.cmake)
endif()

add_subdirectory(src)
if(NAVSPACE_BUILD_PLANNERS)
  add_subdirectory(planners)
endif()
add_subdirectory(src/cli)
if(NAVSPACE_BUILD_TESTS)
  add_subdirectory(tests)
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
configure_package_config_file(cmake/navspaceConfig.cmake.in
        ${CMAKE_CURRENT_BINARY_DIR}/navspaceConfig.cmake
        INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/navspace)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/navspaceConfigVersion.cmake
        COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/navspaceConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/navspaceConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/navspace)
