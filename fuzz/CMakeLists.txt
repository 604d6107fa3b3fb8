# One program per kind of input navspace reads, and one for the whole build.
# - With NAVSPACE_BUILD_FUZZERS (Clang), each links libFuzzer; ctest runs each for
#   NAVSPACE_FUZZ_SECONDS from the kept corpus (fuzz.NAME.smoke) and replays the corpus and every
#   past crash (fuzz.NAME.replay). Longer runs: scripts/fuzz.
# - Without it (any compiler), each links replay_main.cpp and ctest replays the corpus and the
#   past crashes through it: every crash ever found stays a regression test.
set(NAVSPACE_FUZZ_SECONDS 3 CACHE STRING "Seconds each fuzzer runs in the test suite")
set(NAVSPACE_FUZZ_READERS ply pcd xyz orbslam bal colmap_points colmap_images tum kitti
    xyz_trajectory points_auto trajectory_auto)
set(NAVSPACE_FUZZ_TARGETS ${NAVSPACE_FUZZ_READERS} regions_json build)
if(TARGET navspace_cli_front)
  list(APPEND NAVSPACE_FUZZ_TARGETS config)
endif()

foreach(t IN LISTS NAVSPACE_FUZZ_TARGETS)
  if(t STREQUAL "config")
    # The tool's own option registration and config check, without the libraries.
    add_executable(fuzz_${t} config_fuzzer.cpp)
    target_link_libraries(fuzz_${t} PRIVATE navspace_cli_front)
  elseif(t STREQUAL "regions_json")
    add_executable(fuzz_${t} regions_fuzzer.cpp)
  elseif(t STREQUAL "build")
    add_executable(fuzz_${t} build_fuzzer.cpp)
  else()
    add_executable(fuzz_${t} read_fuzzer.cpp)
    target_compile_definitions(fuzz_${t} PRIVATE NAVSPACE_FUZZ_READER="${t}")
  endif()
  if(NOT t STREQUAL "config")
    target_link_libraries(fuzz_${t} PRIVATE navspace::navspace)
  endif()
  target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  if(NAVSPACE_BUILD_FUZZERS)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(fuzz_${t} PRIVATE replay_main.cpp)
  endif()

  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
  endif()
  add_test(NAME fuzz.${t}.replay COMMAND fuzz_${t} -runs=0 ${inputs})
  if(NAVSPACE_BUILD_FUZZERS)
    # New inputs go to a scratch folder in the build tree, never into the source tree.
    set(scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch_${t})
    file(MAKE_DIRECTORY ${scratch})
    add_test(NAME fuzz.${t}.smoke
             COMMAND fuzz_${t} -max_total_time=${NAVSPACE_FUZZ_SECONDS} -timeout=20 -rss_limit_mb=3072
                     -print_final_stats=1 ${scratch} ${inputs})
  endif()
endforeach()
