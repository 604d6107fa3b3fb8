# navspace::fcl: the independent check of robot shapes and swept paths against raw map points.
find_package(fcl 0.6 REQUIRED)

add_library(navspace_fcl point_cloud_checker.cpp)
add_library(navspace::fcl ALIAS navspace_fcl)
target_compile_features(navspace_fcl PUBLIC cxx_std_17)
target_include_directories(navspace_fcl
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# FCL stays private: the public header shows Eigen and navspace types only.
target_link_libraries(navspace_fcl PUBLIC navspace::navspace PRIVATE fcl octomap)
target_compile_options(navspace_fcl PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
set_target_properties(navspace_fcl PROPERTIES
  EXPORT_NAME fcl
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

install(TARGETS navspace_fcl EXPORT navspaceTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/navspace DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

if(NAVSPACE_BUILD_TESTS)
  navspace_add_test(fcl_point_cloud_checker_test test/point_cloud_checker_test.cpp)
  target_link_libraries(fcl_point_cloud_checker_test PRIVATE navspace::fcl)
endif()
