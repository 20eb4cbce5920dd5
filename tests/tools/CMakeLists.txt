# tools_tests: every tests/tools/*_test.cc in one GoogleTest executable.
file(GLOB GRIDPPO_tools_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(GRIDPPO_tools_TESTS)
  add_executable(tools_tests ${GRIDPPO_tools_TESTS})
  target_link_libraries(tools_tests PRIVATE gridppo::tools gridppo_test_support gridppo_flags)
  # CLI tests run the built program; its path comes in as GRIDPPO_CLI.
  target_compile_definitions(tools_tests PRIVATE GRIDPPO_CLI="$<TARGET_FILE:gridppo>")
  add_dependencies(tools_tests gridppo)
  gtest_discover_tests(tools_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tools)
endif()
