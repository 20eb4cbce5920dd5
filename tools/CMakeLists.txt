# tools: the `gridppo` command-line program.
add_executable(gridppo
  main.cc
)
target_link_libraries(gridppo PRIVATE gridppo::ppo gridppo::engine gridppo::nn CLI11::CLI11 fmt::fmt gridppo_flags)
target_compile_definitions(gridppo PRIVATE GRIDPPO_VERSION="${PROJECT_VERSION}" GRIDPPO_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
