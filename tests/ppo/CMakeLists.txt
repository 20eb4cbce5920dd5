# ppo_tests: every tests/ppo/*_test.cc in one GoogleTest executable.
file(GLOB GRIDPPO_ppo_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(GRIDPPO_ppo_TESTS)
  add_executable(ppo_tests ${GRIDPPO_ppo_TESTS})
  target_link_libraries(ppo_tests PRIVATE gridppo::ppo gridppo_test_support gridppo_flags)
  gtest_discover_tests(ppo_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ppo)
endif()
