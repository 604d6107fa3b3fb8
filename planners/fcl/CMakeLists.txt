# navspace::fcl: the independent check of robot shapes and swept paths against raw map points.
find_package(fcl 0.6 REQUIRED)
find_package(octomap REQUIRED)

navspace_integration_library(navspace_fcl fcl point_cloud_checker.cpp octomap_baseline.cpp
                             octomap_export.cpp)
# FCL stays private: the public header shows Eigen and navspace types only.
target_link_libraries(navspace_fcl PUBLIC navspace::navspace PRIVATE fcl octomap)

if(NAVSPACE_BUILD_TESTS)
  navspace_add_test(fcl_point_cloud_checker_test test/point_cloud_checker_test.cpp)
  target_link_libraries(fcl_point_cloud_checker_test PRIVATE navspace::fcl)
  navspace_add_test(fcl_octomap_baseline_test test/octomap_baseline_test.cpp)
  target_link_libraries(fcl_octomap_baseline_test PRIVATE navspace::fcl octomap)
  navspace_add_test(fcl_octomap_export_test test/octomap_export_test.cpp)
  target_link_libraries(fcl_octomap_export_test PRIVATE navspace::fcl navspace::sim octomap)
endif()
