# navspace::ompl: OMPL validity checking, exact motion validation and the region-graph planner
# on navspace regions. OMPL ships an old-style config (variables, no imported target):
# cmake/navspaceOmplTarget.cmake makes ompl::ompl from it, here and in consumers.
find_package(ompl 1.5 REQUIRED)
include(${PROJECT_SOURCE_DIR}/cmake/navspaceOmplTarget.cmake)

navspace_integration_library(navspace_ompl ompl region_validity.cpp region_graph_planner.cpp setup.cpp)
# OMPL types appear in the public headers, so OMPL is a public dependency of this target.
target_link_libraries(navspace_ompl PUBLIC navspace::navspace ompl::ompl)

if(NAVSPACE_BUILD_TESTS)
  navspace_add_test(ompl_region_test test/ompl_test.cpp)
  target_link_libraries(ompl_region_test PRIVATE navspace::ompl)
  navspace_add_test(ompl_regions_vs_fcl_test test/regions_vs_fcl_test.cpp)
  target_link_libraries(ompl_regions_vs_fcl_test PRIVATE navspace::ompl navspace::fcl)
endif()
