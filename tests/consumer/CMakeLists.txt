# A project outside gridppo's tree: find_package(gridppo) from an installed prefix, link gridppo::ppo, train one
# update. tests/consumer/run.cmake installs the build tree, configures and builds this, and runs it.
cmake_minimum_required(VERSION 3.20)
project(gridppo_consumer LANGUAGES CXX)
find_package(gridppo 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE gridppo::ppo)
