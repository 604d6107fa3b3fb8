# Packaging cannot rot: install navspace to a scratch prefix, then configure, build and run a small
# downstream project (downstream/) that does find_package(navspace), links navspace::navspace,
# navspace::ompl and navspace::fcl, builds a map, plans with RRTConnect and checks the path with
# FCL. Twice: with this build's (shared) libraries, and with a static build of the libraries
# made here (BUILD_SHARED_LIBS=OFF, libraries only: a few minutes). No LD_LIBRARY_PATH anywhere:
# installed programs find their libraries through their RUNPATH.
set(_prefix ${CMAKE_CURRENT_BINARY_DIR}/install)
add_test(NAME cmake_export.install
         COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${_prefix})
set_tests_properties(cmake_export.install PROPERTIES FIXTURES_SETUP navspace_installed)

function(navspace_downstream_test name prefix fixture)
  add_test(NAME cmake_export.${name}
           COMMAND ${CMAKE_CTEST_COMMAND}
             --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/downstream ${CMAKE_CURRENT_BINARY_DIR}/${name}
             --build-generator ${CMAKE_GENERATOR}
             --build-options -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
             --test-command downstream)
  set_tests_properties(cmake_export.${name} PROPERTIES FIXTURES_REQUIRED ${fixture}
                       PASS_REGULAR_EXPRESSION "FCL free: yes")
endfunction()
navspace_downstream_test(downstream ${_prefix} navspace_installed)

if(TARGET navspace_cli)
  # The installed tool runs a subcommand (it loads its commands library from the install, which
  # finds the navspace libraries) without LD_LIBRARY_PATH.
  add_test(NAME cmake_export.installed_cli
           COMMAND ${_prefix}/${CMAKE_INSTALL_BINDIR}/navspace demo-data --out ${CMAKE_CURRENT_BINARY_DIR}/installed_cli_data)
  set_tests_properties(cmake_export.installed_cli PROPERTIES FIXTURES_REQUIRED navspace_installed
                       PASS_REGULAR_EXPRESSION "wrote world")
  if(TARGET navspace_plan_commands)
    # And plan, from its own module (the planners' libraries, found the same way).
    set(_map ${CMAKE_CURRENT_BINARY_DIR}/installed_cli_map)
    add_test(NAME cmake_export.installed_cli_plan
             COMMAND sh -c "'${_prefix}/${CMAKE_INSTALL_BINDIR}/navspace' build --out '${_map}' && '${_prefix}/${CMAKE_INSTALL_BINDIR}/navspace' plan --map '${_map}'")
    set_tests_properties(cmake_export.installed_cli_plan PROPERTIES
                         FIXTURES_REQUIRED navspace_installed
                         PASS_REGULAR_EXPRESSION "free of the kept points: yes")
  endif()
endif()

# The static package: the same sources, libraries only.
set(_static_build ${CMAKE_CURRENT_BINARY_DIR}/static_build)
set(_static_prefix ${CMAKE_CURRENT_BINARY_DIR}/static_install)
add_test(NAME cmake_export.static_configure
         COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR} -B ${_static_build} -G ${CMAKE_GENERATOR}
                 -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=OFF -DNAVSPACE_BUILD_TESTS=OFF
                 -DNAVSPACE_BUILD_EXAMPLES=OFF -DNAVSPACE_BUILD_BENCHMARKS=OFF
                 -DNAVSPACE_BUILD_CLI=OFF -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DCMAKE_C_COMPILER=${CMAKE_C_COMPILER})
add_test(NAME cmake_export.static_build
         COMMAND ${CMAKE_COMMAND} --build ${_static_build} --parallel 2)
add_test(NAME cmake_export.static_install
         COMMAND ${CMAKE_COMMAND} --install ${_static_build} --prefix ${_static_prefix})
set_tests_properties(cmake_export.static_configure PROPERTIES FIXTURES_SETUP navspace_static_configured)
set_tests_properties(cmake_export.static_build PROPERTIES FIXTURES_REQUIRED navspace_static_configured
                     FIXTURES_SETUP navspace_static_built TIMEOUT 1500)
set_tests_properties(cmake_export.static_install PROPERTIES FIXTURES_REQUIRED navspace_static_built
                     FIXTURES_SETUP navspace_static_installed)
navspace_downstream_test(downstream_static ${_static_prefix} navspace_static_installed)
