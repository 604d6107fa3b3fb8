# Test helpers, included by the top CMakeLists before any subdirectory so that tests/ and
# planners/ register their tests the same way.
find_package(GTest REQUIRED)
include(GoogleTest)

# Real third-party data lives beside the checkout, never in the repo. Tests that need it skip
# with a message where it is absent. Override with -DNAVSPACE_SHARED_DATA_DIR=...
set(NAVSPACE_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the shared real SLAM data (../shared/data)")

# navspace_add_test(NAME SOURCES...): one GoogleTest executable, its cases registered with ctest
# as NAME.Suite.Case, so `ctest -R NAME` selects one executable and names never collide.
function(navspace_add_test name)
  add_executable(${name} ${ARGN})
  # Every test may use the built-in worlds (navspace::sim); navspace::dense is added where used.
  target_link_libraries(${name} PRIVATE navspace::navspace navspace::sim GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    NAVSPACE_SHARED_DATA_DIR="${NAVSPACE_SHARED_DATA_DIR}"
    NAVSPACE_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp_${name}")
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 120)
endfunction()
