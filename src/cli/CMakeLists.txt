# The command line tool, in four parts:
# - navspace_cli_front (static): the subcommands' options, their registration with CLI11 and the
#   --config check (args.h). No navspace library: the program `navspace` is this and main.cpp,
#   so --help, --version and a bad command line cost a few milliseconds. The config fuzzer
#   checks files against these same options.
# - navspace_core_commands (a module): build (without --dense), eval and demo-data, linking only
#   navspace::navspace and navspace::sim: loading it takes about 2 ms (12 with the libraries'
#   own start), which for a build of the built-in world was once half the pipeline's time.
# - navspace_plan_commands (a module, where OMPL and FCL are found): plan and export, linking the
#   planners (OMPL, FCL, OctoMap, Ipopt) and no PCL surface methods, about 20 ms to load.
# - navspace_commands (a module): build --dense and regulate (and export where there are no
#   planners), linking PCL's surface methods and with them VTK (PCL first, see
#   navspace_load_pcl_first), about 50 ms to load.
# The program loads the module a parsed subcommand needs: from beside itself in the build tree,
# from ${CMAKE_INSTALL_LIBDIR}/navspace when installed.
set(_with_plan FALSE)
if(TARGET navspace::ompl AND TARGET navspace::fcl)
  set(_with_plan TRUE)
endif()

add_library(navspace_cli_front STATIC args.cpp config_check.cpp ${PROJECT_SOURCE_DIR}/src/core/error.cpp)
target_link_libraries(navspace_cli_front PUBLIC CLI11::CLI11 Eigen3::Eigen)
target_include_directories(navspace_cli_front PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
target_compile_features(navspace_cli_front PUBLIC cxx_std_17)
if(_with_plan)
  target_compile_definitions(navspace_cli_front PUBLIC NAVSPACE_WITH_PLAN=1)
endif()

# The commands every module holds, compiled once.
add_library(navspace_commands_common OBJECT build_command.cpp eval_command.cpp
            demo_data_command.cpp follow.cpp map_folder.cpp output_folder.cpp)
set_target_properties(navspace_commands_common PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(navspace_commands_common PRIVATE navspace::navspace navspace::sim
                      CLI11::CLI11 nlohmann_json::nlohmann_json nanoflann::nanoflann)
target_include_directories(navspace_commands_common PRIVATE ${PROJECT_SOURCE_DIR}/src)

add_library(navspace_commands MODULE run.cpp dense_command.cpp
            $<TARGET_OBJECTS:navspace_commands_common>)
add_library(navspace_core_commands MODULE run.cpp no_dense.cpp
            $<TARGET_OBJECTS:navspace_commands_common>)
target_compile_definitions(navspace_commands PRIVATE NAVSPACE_ALL_COMMANDS=1)
navspace_load_pcl_first(navspace_commands)
# pcl_common: the dense commands set PCL's console verbosity (dense_command.cpp).
target_link_libraries(navspace_commands PRIVATE navspace::navspace navspace::dense navspace::sim
                      CLI11::CLI11 nlohmann_json::nlohmann_json nanoflann::nanoflann pcl_common)
target_link_libraries(navspace_core_commands PRIVATE navspace::navspace navspace::sim
                      CLI11::CLI11 nlohmann_json::nlohmann_json nanoflann::nanoflann)
set(_modules navspace_commands navspace_core_commands)
if(_with_plan)
  add_library(navspace_plan_commands MODULE run.cpp no_dense.cpp plan_command.cpp
              export_command.cpp $<TARGET_OBJECTS:navspace_commands_common>)
  target_link_libraries(navspace_plan_commands PRIVATE navspace::navspace navspace::sim
                        navspace::ompl navspace::fcl navspace::trajectory CLI11::CLI11
                        nlohmann_json::nlohmann_json nanoflann::nanoflann)
  target_compile_definitions(navspace_plan_commands PRIVATE NAVSPACE_WITH_PLAN=1
                             NAVSPACE_WITH_OCTOMAP=1 NAVSPACE_WITH_EXPORT=1)
  list(APPEND _modules navspace_plan_commands)
else()
  # No planners: export (without its OctoMap format) runs from the whole module.
  target_sources(navspace_commands PRIVATE export_command.cpp)
  target_compile_definitions(navspace_commands PRIVATE NAVSPACE_WITH_EXPORT=1)
endif()
foreach(_module ${_modules})
  set_target_properties(${_module} PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
                        VISIBILITY_INLINES_HIDDEN ON INSTALL_RPATH "$ORIGIN/..")
  target_include_directories(${_module} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  # Every symbol resolved at link time: a missing source is a build error, not a failure at
  # load. (Not in sanitizer builds: there the runtime's symbols come from the program.)
  if(NOT NAVSPACE_SANITIZE AND NOT NAVSPACE_BUILD_FUZZERS)
    target_link_options(${_module} PRIVATE -Wl,--no-undefined)
  endif()
endforeach()

file(RELATIVE_PATH _commands_from_bin ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/navspace)
add_executable(navspace_cli main.cpp)
set_target_properties(navspace_cli PROPERTIES OUTPUT_NAME navspace)
target_link_libraries(navspace_cli PRIVATE navspace_cli_front ${CMAKE_DL_LIBS})
target_compile_definitions(navspace_cli PRIVATE NAVSPACE_VERSION="${PROJECT_VERSION}"
                           NAVSPACE_COMMANDS_FROM_BIN="${_commands_from_bin}")
add_dependencies(navspace_cli ${_modules})
install(TARGETS navspace_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${_modules} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/navspace)
