# nn_tests: every tests/nn/*_test.cc (see gridppo_module_tests in tests/CMakeLists.txt).
gridppo_module_tests(nn gridppo::nn)
