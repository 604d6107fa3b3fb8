# navspace_add_test() comes from cmake/NavspaceTesting.cmake.
add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(io)
add_subdirectory(filtering)
add_subdirectory(inflation)
add_subdirectory(pipeline)
add_subdirectory(world)
add_subdirectory(evaluation)
add_subdirectory(output)
add_subdirectory(structure)
add_subdirectory(carving)
add_subdirectory(planning)
add_subdirectory(regulation)
add_subdirectory(cli)
# The downstream project builds with the default compiler and no sanitizer runtime: plain builds only.
if(NOT NAVSPACE_SANITIZE AND NOT NAVSPACE_BUILD_FUZZERS)
  add_subdirectory(cmake_export)
endif()

# The code follows .clang-format: every C++ file of the repository (scripts/check-format lists
# them), checked without changing it.
find_program(NAVSPACE_CLANG_FORMAT NAMES clang-format clang-format-14)
if(NAVSPACE_CLANG_FORMAT)
  add_test(NAME format.check COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format ${NAVSPACE_CLANG_FORMAT})
else()
  message(STATUS "clang-format not found: no format.check test (scripts/install-deps installs it)")
endif()
