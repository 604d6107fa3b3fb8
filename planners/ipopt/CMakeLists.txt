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

if(NAVSPACE_BUILD_TESTS)
  navspace_add_test(ipopt_mvie_ipopt_test test/mvie_ipopt_test.cpp)
  # The test also drives the TNLP directly (mvie_ipopt_internal.h), hence the Ipopt headers.
  target_link_libraries(ipopt_mvie_ipopt_test PRIVATE navspace::ipopt PkgConfig::IPOPT)
  target_include_directories(ipopt_mvie_ipopt_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
if(NAVSPACE_BUILD_TESTS)
  # Our barrier-Newton solver against this reference.
  navspace_add_test(ipopt_mvie_compare_test test/mvie_compare_test.cpp)
  target_link_libraries(ipopt_mvie_compare_test PRIVATE navspace::ipopt)
endif()
