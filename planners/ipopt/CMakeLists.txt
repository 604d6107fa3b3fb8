# navspace::ipopt: the Ipopt formulation of the inscribed-ellipsoid problem, the reference for
# navspace::SolveMvie. Debian's Ipopt ships no CMake config, only ipopt.pc.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# SHARED even when BUILD_SHARED_LIBS is OFF: Ipopt stays a PRIVATE link dependency, so the
# exported target needs no PkgConfig::IPOPT in consumers (navspaceConfig.cmake finds Eigen only).
add_library(navspace_ipopt SHARED mvie_ipopt.cpp)
add_library(navspace::ipopt ALIAS navspace_ipopt)
target_compile_features(navspace_ipopt PUBLIC cxx_std_17)
target_include_directories(navspace_ipopt
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(navspace_ipopt
  PUBLIC navspace::navspace
  PRIVATE PkgConfig::IPOPT)
target_compile_options(navspace_ipopt PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
set_target_properties(navspace_ipopt PROPERTIES
  EXPORT_NAME ipopt
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

install(TARGETS navspace_ipopt EXPORT navspaceTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/navspace DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Registered here rather than through navspace_add_test: planners/ is added before tests/, so
# that function does not exist yet.
if(NAVSPACE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(ipopt_mvie_ipopt_test test/mvie_ipopt_test.cpp)
  # The test also drives the TNLP directly (mvie_ipopt_internal.h), hence the Ipopt headers.
  target_link_libraries(ipopt_mvie_ipopt_test
    PRIVATE navspace::ipopt PkgConfig::IPOPT GTest::gtest GTest::gtest_main)
  target_include_directories(ipopt_mvie_ipopt_test
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(ipopt_mvie_ipopt_test PRIVATE
    NAVSPACE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    NAVSPACE_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp_ipopt_mvie_ipopt_test")
  gtest_discover_tests(ipopt_mvie_ipopt_test TEST_PREFIX "ipopt." DISCOVERY_TIMEOUT 120)
  # The top CMakeLists calls enable_testing() after add_subdirectory(planners), so this folder
  # writes no CTestTestfile. Hand the discovered-test list to the top directory, which does;
  # skipped once testing is enabled here (enable_testing() sets CMAKE_TESTING_ENABLED), so the
  # tests are never registered twice.
  if(NOT CMAKE_TESTING_ENABLED)
    get_property(_navspace_ipopt_test_includes DIRECTORY PROPERTY TEST_INCLUDE_FILES)
    set_property(DIRECTORY "${PROJECT_SOURCE_DIR}" APPEND PROPERTY
                 TEST_INCLUDE_FILES ${_navspace_ipopt_test_includes})
  endif()
endif()
