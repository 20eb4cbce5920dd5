# ppo_tests: every tests/ppo/*_test.cc (see gridppo_module_tests in tests/CMakeLists.txt).
gridppo_module_tests(ppo gridppo::ppo)
