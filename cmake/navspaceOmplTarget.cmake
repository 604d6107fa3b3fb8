# OMPL 1.5 ships an old-style config: variables with absolute paths, no imported target. This
# file, used by navspace's build and by navspaceConfig.cmake in a consumer, makes the target
# `ompl::ompl` (the name newer OMPL configs define themselves) from those variables, so the
# exported navspace::ompl names a target instead of this machine's paths.
if(NOT TARGET ompl::ompl)
  add_library(ompl::ompl INTERFACE IMPORTED)
  set(_navspace_ompl_includes ${OMPL_INCLUDE_DIRS})
  # The compiler's own include folder must not become a -isystem folder (it breaks #include_next
  # in the C++ standard headers).
  list(REMOVE_ITEM _navspace_ompl_includes /usr/include /usr/local/include)
  set_target_properties(ompl::ompl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${_navspace_ompl_includes}"
    INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
  unset(_navspace_ompl_includes)
endif()
