add_library(navspace)
add_library(navspace::navspace ALIAS navspace)

# Each stage lists its own sources in sources.cmake beside them (no globbing).
include(core/sources.cmake)
include(geometry/sources.cmake)
include(io/sources.cmake)
include(filtering/sources.cmake)
include(seeding/sources.cmake)
include(inflation/sources.cmake)
include(world/sources.cmake)
include(evaluation/sources.cmake)
include(render/sources.cmake)
include(output/sources.cmake)
include(structure/sources.cmake)
include(carving/sources.cmake)
include(planning/sources.cmake)
include(regulation/sources.cmake)

target_compile_features(navspace PUBLIC cxx_std_17)
target_include_directories(navspace
  PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(navspace
  PUBLIC Eigen3::Eigen
  PRIVATE nanoflann::nanoflann nlohmann_json::nlohmann_json TBB::tbb CGAL::CGAL Boost::headers
          ${NAVSPACE_PCL_LIBRARIES} octomap)
target_include_directories(navspace SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(navspace PRIVATE ${PCL_DEFINITIONS})
target_compile_options(navspace PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
# Inline functions (Eigen's template instances among them) stay inside the library: they never
# stand in for another library's own (see NAVSPACE_PCL_LIBRARIES).
set_target_properties(navspace PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                      VISIBILITY_INLINES_HIDDEN ON)

install(TARGETS navspace EXPORT navspaceTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The command line tool (src/cli) is added by the top-level CMakeLists, after planners/.
