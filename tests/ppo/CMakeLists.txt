# ppo_tests: the tests/ppo/*_test.cc listed below (see gridppo_module_tests in tests/CMakeLists.txt).
gridppo_module_tests(ppo gridppo::ppo
  actor_pool_test.cc checkpoint_domain_test.cc checkpoint_test.cc communicator_test.cc config_overflow_test.cc config_test.cc elliptical_bonus_test.cc errors_test.cc
  gae_test.cc learner_test.cc loss_test.cc policy_store_test.cc progress_csv_test.cc progress_logger_test.cc
  rank_moments_test.cc rank_slice_test.cc
  reward_scaling_test.cc reward_shaping_test.cc rng_domains_test.cc rollout_test.cc run_identity_test.cc
  running_mean_std_test.cc schedule_test.cc
  state_registry_test.cc trainer_test.cc truncation_test.cc vec_normalize_test.cc)

# The communicator under mpirun -np 2: the same tests with the process's World made first (as main.cc does).
# Release stage only, as tests/tools' mpi_tests.
if(GRIDPPO_MPI AND GRIDPPO_SANITIZE STREQUAL "")
  add_executable(communicator_mpi_tests communicator_test.cc)
  target_compile_definitions(communicator_mpi_tests PRIVATE GRIDPPO_COMMUNICATOR_MAIN)
  target_link_libraries(communicator_mpi_tests PRIVATE gridppo::ppo GTest::gtest gridppo_flags)
  add_test(NAME CommunicatorTest.UnderMpirunWithTwoRanks
           COMMAND ${MPIEXEC_EXECUTABLE} -np 2 --oversubscribe $<TARGET_FILE:communicator_mpi_tests>)
  # CI runs as root, which Open MPI refuses unless both variables say otherwise.
  set_tests_properties(CommunicatorTest.UnderMpirunWithTwoRanks PROPERTIES LABELS "ppo;mpi" TIMEOUT 60
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()

# Data-parallel learners under mpirun -np 2 (tests/ppo/data_parallel_test.cc): both ranks run every test in step.
if(GRIDPPO_MPI AND GRIDPPO_SANITIZE STREQUAL "")
  add_executable(data_parallel_mpi_tests data_parallel_test.cc)
  target_link_libraries(data_parallel_mpi_tests PRIVATE gridppo::ppo gridppo_test_support GTest::gtest gridppo_flags)
  add_test(NAME DataParallelTest.UnderMpirunWithTwoRanks
           COMMAND ${MPIEXEC_EXECUTABLE} -np 2 --oversubscribe $<TARGET_FILE:data_parallel_mpi_tests>)
  set_tests_properties(DataParallelTest.UnderMpirunWithTwoRanks PROPERTIES LABELS "ppo;mpi" TIMEOUT 300
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()
