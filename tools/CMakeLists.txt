# tools: the `gridppo` command-line program; one cmd_*.cc per subcommand, registered in main.cc.
file(GLOB GRIDPPO_TOOLS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(gridppo ${GRIDPPO_TOOLS_SOURCES})
target_link_libraries(gridppo PRIVATE gridppo::ppo gridppo::engine gridppo::nn CLI11::CLI11 fmt::fmt
  nlohmann_json::nlohmann_json gridppo_flags)
target_compile_definitions(gridppo PRIVATE GRIDPPO_VERSION="${PROJECT_VERSION}" GRIDPPO_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
