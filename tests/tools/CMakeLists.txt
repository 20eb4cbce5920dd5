# tools_tests: the tests/tools/*_test.cc listed below (see gridppo_module_tests in tests/CMakeLists.txt).
gridppo_module_tests(tools gridppo::tools
  ablate_groups_test.cc cli_bounds_test.cc cli_test.cc interval_estimates_test.cc pictures_test.cc
  reliability_bad_file_test.cc reliability_disk_test.cc reliability_kill_test.cc reliability_memory_test.cc
  reliability_nonfinite_test.cc reliability_outputs_test.cc reliability_pipe_test.cc reliability_rundir_test.cc
  reliability_side_effects_test.cc reliability_signal_test.cc replay_cli_test.cc reproduce_eval_test.cc
  reproduce_precision_test.cc reproduce_task_test.cc
  session_pool_test.cc suite_cli_test.cc)
target_link_libraries(tools_tests PRIVATE ZLIB::ZLIB)  # reliability_bad_file_test signs checkpoints the old way
# CLI tests run the built program; its path comes in as GRIDPPO_CLI.
target_compile_definitions(tools_tests PRIVATE GRIDPPO_CLI="$<TARGET_FILE:gridppo>")
add_dependencies(tools_tests gridppo)

# mpi_tests: sweeps and data-parallel training under mpirun (tests/tools/mpi_sweep_test.cc, mpi_train_test.cc),
# labelled mpi. They start mpirun themselves, as
# root in CI (the test sets the two variables without which Open MPI refuses root). Release stage only: the
# sanitizer stages check the same sweep code through its single-process path (reproduce and reliability tests), and
# CI has no minutes to spare for a second pass of the multi-process ones.
if(GRIDPPO_MPI AND GRIDPPO_SANITIZE STREQUAL "")
  add_executable(mpi_tests mpi_sweep_test.cc mpi_train_test.cc)
  target_link_libraries(mpi_tests PRIVATE gridppo::tools gridppo_test_support gridppo_flags)
  target_compile_definitions(mpi_tests PRIVATE GRIDPPO_CLI="$<TARGET_FILE:gridppo>"
                             GRIDPPO_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(mpi_tests gridppo)
  gtest_discover_tests(mpi_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS mpi)
endif()
