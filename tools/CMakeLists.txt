# tools: the `gridppo` command-line program. Everything but main.cc lives in gridppo_tools, one cmd_*.cc per
# subcommand (registered in main.cc), so the tests can link the pieces (statistics, progress, sessions) directly.
file(GLOB GRIDPPO_TOOLS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM GRIDPPO_TOOLS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
add_library(gridppo_tools STATIC ${GRIDPPO_TOOLS_SOURCES})
add_library(gridppo::tools ALIAS gridppo_tools)
target_include_directories(gridppo_tools PUBLIC ${PROJECT_SOURCE_DIR})
# Plots are drawn with cairo (Debian libcairo2-dev; text in DejaVu Sans from fonts-dejavu-core). libpng and giflib
# are PUBLIC because the tests decode the pictures with the same libraries.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
target_link_libraries(gridppo_tools PUBLIC gridppo::ppo gridppo::engine gridppo::nn CLI11::CLI11 fmt::fmt
  nlohmann_json::nlohmann_json PNG::PNG GIF::GIF PRIVATE PkgConfig::CAIRO gridppo_flags)
target_compile_definitions(gridppo_tools PRIVATE GRIDPPO_VERSION="${PROJECT_VERSION}"
  GRIDPPO_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

add_executable(gridppo main.cc)
target_link_libraries(gridppo PRIVATE gridppo::tools gridppo_flags)
target_compile_definitions(gridppo PRIVATE GRIDPPO_VERSION="${PROJECT_VERSION}" GRIDPPO_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
