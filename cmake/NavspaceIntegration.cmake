# navspace_integration_library(TARGET EXPORT_NAME [SHARED] SOURCES...): a library of planners/
# (OMPL, FCL) or reference/ (Ipopt), exported as navspace::EXPORT_NAME, its public headers in
# include/navspace/EXPORT_NAME/ beside the CMakeLists that calls this: folder, include path,
# namespace (navspace::EXPORT_NAME) and target say the same word.
function(navspace_integration_library target export_name)
  add_library(${target} ${ARGN})
  add_library(navspace::${export_name} ALIAS ${target})
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_include_directories(${target}
    PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  set_target_properties(${target} PROPERTIES
    EXPORT_NAME ${export_name}
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    VISIBILITY_INLINES_HIDDEN ON)
  install(TARGETS ${target} EXPORT navspaceTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/navspace DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

