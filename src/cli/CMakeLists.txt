# The command line tool, in two parts:
# - navspace_cli_front (static): the subcommands' options, their registration with CLI11 and the
#   --config check (args.h). No navspace library: the program `navspace` is this and main.cpp,
#   so --help, --version and a bad command line cost a few milliseconds. The config fuzzer
#   checks files against these same options.
# - navspace_commands (a module): the subcommands' work (commands.h), linking the libraries
#   (PCL first, see navspace_load_pcl_first). The program loads it to run a parsed subcommand:
#   from beside itself in the build tree, from ${CMAKE_INSTALL_LIBDIR}/navspace when installed.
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

add_library(navspace_commands MODULE run.cpp build_command.cpp eval_command.cpp demo_data_command.cpp
            dense_command.cpp export_command.cpp follow.cpp map_folder.cpp output_folder.cpp)
set_target_properties(navspace_commands PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
navspace_load_pcl_first(navspace_commands)
target_link_libraries(navspace_commands PRIVATE navspace::navspace navspace::dense navspace::sim
                      CLI11::CLI11 nlohmann_json::nlohmann_json nanoflann::nanoflann)
target_include_directories(navspace_commands PRIVATE ${PROJECT_SOURCE_DIR}/src)
if(_with_plan)
  target_sources(navspace_commands PRIVATE plan_command.cpp)
  target_link_libraries(navspace_commands PRIVATE navspace::ompl navspace::fcl navspace::trajectory)
  target_compile_definitions(navspace_commands PRIVATE NAVSPACE_WITH_PLAN=1 NAVSPACE_WITH_OCTOMAP=1)
endif()

file(RELATIVE_PATH _commands_from_bin ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/navspace)
add_executable(navspace_cli main.cpp)
set_target_properties(navspace_cli PROPERTIES OUTPUT_NAME navspace)
target_link_libraries(navspace_cli PRIVATE navspace_cli_front ${CMAKE_DL_LIBS})
target_compile_definitions(navspace_cli PRIVATE NAVSPACE_VERSION="${PROJECT_VERSION}"
                           NAVSPACE_COMMANDS_FROM_BIN="${_commands_from_bin}")
add_dependencies(navspace_cli navspace_commands)
set_target_properties(navspace_commands PROPERTIES INSTALL_RPATH "$ORIGIN/..")
# Every symbol resolved at link time: a missing source is a build error, not a failure at load.
# (Not in sanitizer builds: there the runtime's symbols come from the program.)
if(NOT NAVSPACE_SANITIZE AND NOT NAVSPACE_BUILD_FUZZERS)
  target_link_options(navspace_commands PRIVATE -Wl,--no-undefined)
endif()
install(TARGETS navspace_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS navspace_commands LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/navspace)
