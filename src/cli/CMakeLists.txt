# The subcommands as a library (the fuzzers check config files against the real options), and the
# tool around them.
add_library(navspace_cli_commands STATIC build_command.cpp eval_command.cpp demo_data_command.cpp
            dense_command.cpp map_folder.cpp config_check.cpp output_folder.cpp)
target_link_libraries(navspace_cli_commands PUBLIC navspace::navspace navspace::dense navspace::sim CLI11::CLI11
                      nlohmann_json::nlohmann_json)
target_include_directories(navspace_cli_commands PUBLIC ${PROJECT_SOURCE_DIR}/src)

add_executable(navspace_cli main.cpp)
set_target_properties(navspace_cli PROPERTIES OUTPUT_NAME navspace)
navspace_load_pcl_first(navspace_cli)
target_link_libraries(navspace_cli PRIVATE navspace_cli_commands)
# `navspace plan` needs the planning integrations (planners/).
if(TARGET navspace::ompl AND TARGET navspace::fcl)
  target_sources(navspace_cli PRIVATE plan_command.cpp)
  target_link_libraries(navspace_cli PRIVATE navspace::ompl navspace::fcl)
  target_compile_definitions(navspace_cli PRIVATE NAVSPACE_WITH_PLAN=1)
endif()
install(TARGETS navspace_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
