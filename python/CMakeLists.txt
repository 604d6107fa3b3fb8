# The navspace Python module (NAVSPACE_BUILD_PYTHON): navspace/_navspace, a pybind11 extension,
# and the package around it (navspace/__init__.py, the type stubs), laid out in
# ${CMAKE_BINARY_DIR}/python so that PYTHONPATH=build/python imports it from the build tree.
# It links the core and the built-in worlds only: neither PCL's surface libraries nor OMPL, so the
# load-order rule of the top CMakeLists (navspace_load_pcl_first) does not arise.
# The interpreter Debian's python3-numpy, python3-pytest and pybind11-dev serve: /usr/bin/python3,
# where it exists, ahead of another python3 on PATH (pyenv, a virtualenv without NumPy);
# -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

pybind11_add_module(navspace_python MODULE src/module.cpp src/planning.cpp)
target_link_libraries(navspace_python PRIVATE navspace navspace_sim)
target_compile_options(navspace_python PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
set(_package_dir ${CMAKE_BINARY_DIR}/python/navspace)
set_target_properties(navspace_python PROPERTIES
  OUTPUT_NAME _navspace
  LIBRARY_OUTPUT_DIRECTORY ${_package_dir}
  # The build tree's module finds the build tree's libraries; the installed one those beside it.
  BUILD_RPATH "$<TARGET_FILE_DIR:navspace>")

set(_package_files __init__.py _navspace.pyi py.typed)
foreach(f ${_package_files})
  configure_file(navspace/${f} ${_package_dir}/${f} COPYONLY)
endforeach()

# Installed where the interpreter looks under the install prefix: on Debian
# lib/python3.X/dist-packages (in sys.path for the prefixes /usr/local and /usr), elsewhere the
# posix_prefix scheme's platlib (lib/python3.X/site-packages); NAVSPACE_PYTHON_INSTALL_DIR
# (relative to the prefix) overrides it. The module finds navspace's libraries relative to itself.
if(NOT DEFINED NAVSPACE_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c [=[
import sys, sysconfig
if "deb_system" in sysconfig.get_scheme_names():
    print("lib/python%d.%d/dist-packages" % sys.version_info[:2])
else:
    print(sysconfig.get_path("platlib", "posix_prefix", vars={"platbase": "", "base": ""}).lstrip("/"))
]=]
    OUTPUT_VARIABLE _python_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(NAVSPACE_PYTHON_INSTALL_DIR ${_python_dir} CACHE STRING
      "Where the Python package is installed, relative to the install prefix")
endif()
file(RELATIVE_PATH _to_libs /prefix/${NAVSPACE_PYTHON_INSTALL_DIR}/navspace /prefix/${CMAKE_INSTALL_LIBDIR})
set_target_properties(navspace_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_to_libs}")
install(TARGETS navspace_python LIBRARY DESTINATION ${NAVSPACE_PYTHON_INSTALL_DIR}/navspace)
foreach(f ${_package_files})
  install(FILES navspace/${f} DESTINATION ${NAVSPACE_PYTHON_INSTALL_DIR}/navspace)
endforeach()

if(NAVSPACE_BUILD_TESTS)
  # pytest over tests/python: the module against the C++ results (the CLI's), bad input, the
  # vectorised queries, the example.
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${PROJECT_SOURCE_DIR}/tests/python)
  set(_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "NAVSPACE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
           "NAVSPACE_DATA_DIR=${NAVSPACE_SHARED_DATA_DIR}")
  if(TARGET navspace_cli)
    list(APPEND _env "NAVSPACE_CLI=$<TARGET_FILE:navspace_cli>")
  endif()
  set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 900)
endif()
