# tools_tests: the tests/tools/*_test.cc listed below (see gridppo_module_tests in tests/CMakeLists.txt).
gridppo_module_tests(tools gridppo::tools
  cli_bounds_test.cc cli_test.cc interval_estimates_test.cc pictures_test.cc reliability_bad_file_test.cc
  reliability_disk_test.cc reliability_kill_test.cc reliability_nonfinite_test.cc reliability_outputs_test.cc
  reliability_rundir_test.cc reliability_signal_test.cc replay_cli_test.cc reproduce_task_test.cc
  session_pool_test.cc)
target_link_libraries(tools_tests PRIVATE ZLIB::ZLIB)  # reliability_bad_file_test signs checkpoints the old way
# CLI tests run the built program; its path comes in as GRIDPPO_CLI.
target_compile_definitions(tools_tests PRIVATE GRIDPPO_CLI="$<TARGET_FILE:gridppo>")
add_dependencies(tools_tests gridppo)
