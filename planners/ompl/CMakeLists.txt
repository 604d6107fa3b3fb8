# navspace::ompl: OMPL validity checking, exact motion validation and the region-graph planner
# on navspace regions. OMPL ships an old-style config (variables, no imported target).
find_package(ompl 1.5 REQUIRED)

add_library(navspace_ompl region_validity.cpp region_graph_planner.cpp setup.cpp)
add_library(navspace::ompl ALIAS navspace_ompl)
target_compile_features(navspace_ompl PUBLIC cxx_std_17)
target_include_directories(navspace_ompl
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# OMPL types appear in the public headers, so OMPL is a public dependency of this target.
target_include_directories(navspace_ompl SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
target_link_libraries(navspace_ompl PUBLIC navspace::navspace ${OMPL_LIBRARIES})
target_compile_options(navspace_ompl PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
set_target_properties(navspace_ompl PROPERTIES
  EXPORT_NAME ompl
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

install(TARGETS navspace_ompl EXPORT navspaceTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/navspace DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

if(NAVSPACE_BUILD_TESTS)
  navspace_add_test(ompl_region_test test/ompl_test.cpp)
  target_link_libraries(ompl_region_test PRIVATE navspace::ompl)
  navspace_add_test(ompl_regions_vs_fcl_test test/regions_vs_fcl_test.cpp)
  target_link_libraries(ompl_regions_vs_fcl_test PRIVATE navspace::ompl navspace::fcl)
endif()
