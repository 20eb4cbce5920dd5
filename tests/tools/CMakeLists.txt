# tools_tests: every tests/tools/*_test.cc (see gridppo_module_tests in tests/CMakeLists.txt).
gridppo_module_tests(tools gridppo::tools)
# CLI tests run the built program; its path comes in as GRIDPPO_CLI.
target_compile_definitions(tools_tests PRIVATE GRIDPPO_CLI="$<TARGET_FILE:gridppo>")
add_dependencies(tools_tests gridppo)
