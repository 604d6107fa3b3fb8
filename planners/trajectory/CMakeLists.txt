# navspace::trajectory: the corridor trajectory optimizer (Bezier pieces held inside the regions,
# durations chosen by the optimizer). Ipopt is private, through pkg-config (Debian's Ipopt has no
# CMake config); SHARED even when BUILD_SHARED_LIBS is OFF, so consumers never need Ipopt.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

navspace_integration_library(navspace_trajectory trajectory SHARED
  bezier.cpp corridor.cpp full_ipopt.cpp qcqp_banded.cpp qcqp_ipopt.cpp)
target_link_libraries(navspace_trajectory PUBLIC navspace::navspace PRIVATE PkgConfig::IPOPT)

if(NAVSPACE_BUILD_TESTS)
  navspace_add_test(trajectory_corridor_test test/corridor_test.cpp)
  target_link_libraries(trajectory_corridor_test PRIVATE navspace::trajectory navspace::fcl)
  # The tests check the internal problem's derivatives too.
  target_include_directories(trajectory_corridor_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
