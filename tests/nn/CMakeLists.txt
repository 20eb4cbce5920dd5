# nn_tests: the tests/nn/*_test.cc listed below (see gridppo_module_tests in tests/CMakeLists.txt).
gridppo_module_tests(nn gridppo::nn
  actor_critic_test.cc allocation_test.cc atomic_file_test.cc categorical_test.cc dense_backward_test.cc
  dense_bf16_test.cc dense_forward_test.cc fixed_divisor_test.cc init_test.cc input_rows_test.cc lane_math_test.cc
  layers_test.cc optim_test.cc precision_test.cc safetensors_test.cc user_file_test.cc)
target_link_libraries(nn_tests PRIVATE ZLIB::ZLIB)  # safetensors_test signs hand-written headers
