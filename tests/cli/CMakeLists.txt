navspace_add_test(cli_test cli_test.cpp)
target_compile_definitions(cli_test PRIVATE NAVSPACE_CLI="$<TARGET_FILE:navspace_cli>")
add_dependencies(cli_test navspace_cli)
