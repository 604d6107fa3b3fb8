# Packaging cannot rot: install navspace to a scratch prefix, then configure, build and run a
# small downstream project that does find_package(navspace) and links navspace::navspace.
set(_prefix ${CMAKE_CURRENT_BINARY_DIR}/install)
add_test(NAME cmake_export.install
         COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${_prefix})
add_test(NAME cmake_export.downstream
         COMMAND ${CMAKE_CTEST_COMMAND}
           --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/downstream ${CMAKE_CURRENT_BINARY_DIR}/downstream
           --build-generator ${CMAKE_GENERATOR}
           --build-options -DCMAKE_PREFIX_PATH=${_prefix} -DCMAKE_BUILD_TYPE=Release
           --test-command downstream)
set_tests_properties(cmake_export.downstream PROPERTIES DEPENDS cmake_export.install
                     ENVIRONMENT "LD_LIBRARY_PATH=${_prefix}/lib:${_prefix}/lib/x86_64-linux-gnu")
set_tests_properties(cmake_export.install PROPERTIES FIXTURES_SETUP navspace_installed)
set_tests_properties(cmake_export.downstream PROPERTIES FIXTURES_REQUIRED navspace_installed)
