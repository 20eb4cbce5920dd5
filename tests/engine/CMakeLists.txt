# engine_tests: every tests/engine/*_test.cc in one GoogleTest executable.
file(GLOB GRIDPPO_engine_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(GRIDPPO_engine_TESTS)
  add_executable(engine_tests ${GRIDPPO_engine_TESTS})
  target_link_libraries(engine_tests PRIVATE gridppo::engine gridppo_test_support gridppo_flags)
  gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS engine)
endif()
