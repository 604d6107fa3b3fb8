# navspace::reference: the Ipopt formulation of the inscribed-ellipsoid problem, the reference for
# navspace::SolveMvie. Debian's Ipopt ships no CMake config, only ipopt.pc.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# SHARED even when BUILD_SHARED_LIBS is OFF: Ipopt stays a PRIVATE link dependency, so the
# exported target needs no PkgConfig::IPOPT in consumers (navspaceConfig.cmake finds Eigen only).
navspace_integration_library(navspace_reference reference SHARED mvie_ipopt.cpp)
target_link_libraries(navspace_reference
  PUBLIC navspace::navspace
  PRIVATE PkgConfig::IPOPT)

if(NAVSPACE_BUILD_TESTS)
  navspace_add_test(reference_mvie_ipopt_test test/mvie_ipopt_test.cpp)
  # The test also drives the TNLP directly (mvie_ipopt_internal.h), hence the Ipopt headers.
  target_link_libraries(reference_mvie_ipopt_test PRIVATE navspace::reference PkgConfig::IPOPT)
  target_include_directories(reference_mvie_ipopt_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
if(NAVSPACE_BUILD_TESTS)
  # Our barrier-Newton solver against this reference.
  navspace_add_test(reference_mvie_compare_test test/mvie_compare_test.cpp)
  target_link_libraries(reference_mvie_compare_test PRIVATE navspace::reference)
endif()
