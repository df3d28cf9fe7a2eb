arabesque_test(cli_args_test args_test.cpp LIBS server_cli)
arabesque_test(cli_commands_test commands_test.cpp LIBS server_cli nlohmann_json::nlohmann_json)
target_compile_definitions(cli_commands_test PRIVATE ARABESQUE_BIN="$<TARGET_FILE:arabesque>")
add_dependencies(cli_commands_test arabesque)
