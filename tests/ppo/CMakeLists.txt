# ppo_tests: the tests/ppo/*_test.cc listed below (see gridppo_module_tests in tests/CMakeLists.txt).
gridppo_module_tests(ppo gridppo::ppo
  actor_pool_test.cc checkpoint_test.cc config_overflow_test.cc config_test.cc elliptical_bonus_test.cc errors_test.cc
  gae_test.cc learner_test.cc loss_test.cc policy_store_test.cc progress_csv_test.cc progress_logger_test.cc
  reward_scaling_test.cc reward_shaping_test.cc rng_domains_test.cc rollout_test.cc run_identity_test.cc
  running_mean_std_test.cc schedule_test.cc
  state_registry_test.cc trainer_test.cc truncation_test.cc vec_normalize_test.cc)
