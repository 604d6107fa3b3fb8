# The libraries, by what they depend on (each stage lists its sources in sources.cmake beside
# them, no globbing):
# - navspace::navspace  the core: geometry, io, filtering, structure, carving, seeding, inflation,
#                       planning, output and the top view. Public dependency: Eigen.
# - navspace::dense     regulation and refinement (PCL's surface methods, which load VTK).
# - navspace::sim       the built-in worlds, their ground truth and the evaluation against it.
# Everything else stays private: a shared build exports Eigen alone, a static one the private
# libraries for the linker, found again by navspaceConfig.cmake.
add_library(navspace)
add_library(navspace::navspace ALIAS navspace)
add_library(navspace_dense)
add_library(navspace::dense ALIAS navspace_dense)
add_library(navspace_sim)
add_library(navspace::sim ALIAS navspace_sim)

include(core/sources.cmake)
include(geometry/sources.cmake)
include(io/sources.cmake)
include(filtering/sources.cmake)
include(seeding/sources.cmake)
include(inflation/sources.cmake)
include(pipeline/sources.cmake)
include(structure/sources.cmake)
include(carving/sources.cmake)
include(planning/sources.cmake)
include(output/sources.cmake)
include(render/sources.cmake)
include(regulation/sources.cmake)
include(world/sources.cmake)
include(evaluation/sources.cmake)

foreach(lib navspace navspace_dense navspace_sim)
  target_compile_features(${lib} PUBLIC cxx_std_17)
  target_include_directories(${lib}
    PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE
      ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${lib} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  # Inline functions (Eigen's template instances among them) stay inside the library: they never
  # stand in for another library's own (see navspace_load_pcl_first in the top CMakeLists).
  set_target_properties(${lib} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                        VISIBILITY_INLINES_HIDDEN ON)
endforeach()
set_target_properties(navspace_dense PROPERTIES EXPORT_NAME dense)
set_target_properties(navspace_sim PROPERTIES EXPORT_NAME sim)

# Header-only private dependencies are for the build alone: a static library's export lists
# only what the linker needs.
target_link_libraries(navspace
  PUBLIC Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:nanoflann::nanoflann> $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
          $<BUILD_INTERFACE:Boost::headers> TBB::tbb CGAL::CGAL ${NAVSPACE_PCL_CORE_LIBRARIES})
target_link_libraries(navspace_dense
  PUBLIC navspace
  PRIVATE $<BUILD_INTERFACE:nanoflann::nanoflann> $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
          ${NAVSPACE_PCL_DENSE_LIBRARIES})
target_link_libraries(navspace_sim
  PUBLIC navspace
  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
foreach(lib navspace navspace_dense)
  target_include_directories(${lib} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(${lib} PRIVATE ${PCL_DEFINITIONS})
endforeach()

install(TARGETS navspace navspace_dense navspace_sim EXPORT navspaceTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The command line tool (src/cli) is added by the top-level CMakeLists, after planners/.
