# nn_tests: every tests/nn/*_test.cc in one GoogleTest executable.
file(GLOB GRIDPPO_nn_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(GRIDPPO_nn_TESTS)
  add_executable(nn_tests ${GRIDPPO_nn_TESTS})
  target_link_libraries(nn_tests PRIVATE gridppo::nn gridppo_test_support gridppo_flags)
  gtest_discover_tests(nn_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS nn)
endif()
