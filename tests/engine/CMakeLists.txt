# engine_tests: every tests/engine/*_test.cc (see gridppo_module_tests in tests/CMakeLists.txt).
gridppo_module_tests(engine gridppo::engine)
