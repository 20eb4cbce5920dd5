# tools: the `gridppo` command-line program. Everything but main.cc lives in gridppo_tools, one cmd_*.cc per
# subcommand (registered in main.cc), so the tests can link the pieces (statistics, progress, sessions) directly.
add_library(gridppo_tools STATIC
  checkpoint_target.cc cmd_ablate.cc cmd_bench.cc cmd_bench_train.cc cmd_eval.cc cmd_render.cc cmd_replay.cc
  cmd_reproduce.cc cmd_tasks.cc cmd_train.cc config_options.cc gif_writer.cc host_scaling.cc interval_estimates.cc learning_curve.cc
  list_flags.cc name_flags.cc numeric_flags.cc plot.cc process_usage.cc progress_bar.cc run_dir.cc session_pool.cc
  standard_output.cc stop_signal.cc sweep_outputs.cc train_session.cc)
add_library(gridppo::tools ALIAS gridppo_tools)
target_include_directories(gridppo_tools PUBLIC ${PROJECT_SOURCE_DIR})
# Plots are drawn with cairo (Debian libcairo2-dev; text in DejaVu Sans from fonts-dejavu-core). libpng and giflib
# are PUBLIC because the tests decode the pictures with the same libraries.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# CLI11 2.1 is header-only with no compiled mode: parsing it costs about 6 s per translation unit at -O3, paid by
# every command's file in each of CI's builds. One precompiled header pays it once per build.
target_precompile_headers(gridppo_tools PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h>)
# The front-end's files also compile in batches (one translation unit per batch) in every build, as the sanitizer
# builds compile everything: the header-only libraries' inline code they share is then compiled once per batch, not
# once per file (its 22 files took 186 of the Release build's 542 compile-seconds one file at a time).
set_target_properties(gridppo_tools PROPERTIES UNITY_BUILD ON)
target_link_libraries(gridppo_tools PUBLIC gridppo::ppo gridppo::engine gridppo::nn CLI11::CLI11 fmt::fmt
  nlohmann_json::nlohmann_json PNG::PNG GIF::GIF PRIVATE PkgConfig::CAIRO gridppo_flags)
# The one definition of the version string: project(VERSION) in the top-level CMakeLists.txt, passed on to every
# target that links gridppo_tools (the CLI included).
target_compile_definitions(gridppo_tools PUBLIC GRIDPPO_VERSION="${PROJECT_VERSION}"
  GRIDPPO_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

add_executable(gridppo main.cc)
target_link_libraries(gridppo PRIVATE gridppo::tools gridppo_flags)
