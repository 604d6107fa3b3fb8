# navspace::ompl: OMPL validity checking, exact motion validation and the region-graph planner
# on navspace regions. OMPL ships an old-style config (variables, no imported target).
find_package(ompl 1.5 REQUIRED)

navspace_planner_library(navspace_ompl ompl region_validity.cpp region_graph_planner.cpp setup.cpp)
# OMPL types appear in the public headers, so OMPL is a public dependency of this target.
target_include_directories(navspace_ompl SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
set(NAVSPACE_PCL_LINKER_FILES)
foreach(lib ${NAVSPACE_PCL_LIBRARIES})
  list(APPEND NAVSPACE_PCL_LINKER_FILES "$<TARGET_LINKER_FILE:${lib}>")
endforeach()
# PCL ahead of OMPL in every consumer, kept even where nothing references it directly (see
# NAVSPACE_PCL_LIBRARIES in the top-level CMakeLists).
target_link_libraries(navspace_ompl
  PUBLIC navspace::navspace
  INTERFACE "-Wl,--no-as-needed" ${NAVSPACE_PCL_LINKER_FILES} "-Wl,--as-needed"
  PUBLIC ${OMPL_LIBRARIES})

if(NAVSPACE_BUILD_TESTS)
  navspace_add_test(ompl_region_test test/ompl_test.cpp)
  target_link_libraries(ompl_region_test PRIVATE navspace::ompl)
  navspace_add_test(ompl_regions_vs_fcl_test test/regions_vs_fcl_test.cpp)
  target_link_libraries(ompl_regions_vs_fcl_test PRIVATE navspace::ompl navspace::fcl)
endif()
