# libFuzzer harnesses for the parsers that read user files: traces (engine), configs and checkpoints (ppo), the
# engine-state check a checkpoint's env columns pass through (env_state), and progress.csv as a resume checks it
# (ppo/progress_csv.h).
# Built only with -DGRIDPPO_BUILD_FUZZERS=ON and clang; the top-level file then compiles every gridppo library with
# -fsanitize=fuzzer-no-link,address,undefined. Run them with tools/fuzz TARGET SECONDS.
foreach(name trace config checkpoint env_state)
  add_executable(${name}_fuzzer ${name}_fuzzer.cc)
  target_link_libraries(${name}_fuzzer PRIVATE gridppo_flags)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()
foreach(name trace config checkpoint)
  target_link_libraries(${name}_fuzzer PRIVATE gridppo::ppo)
endforeach()
target_link_libraries(env_state_fuzzer PRIVATE gridppo::engine)  # the engine alone: a short build
# The progress.csv check is one self-contained file: the harness compiles it alone, not the whole ppo library.
add_executable(progress_fuzzer progress_fuzzer.cc ${PROJECT_SOURCE_DIR}/ppo/progress_csv.cc)
target_include_directories(progress_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(progress_fuzzer PRIVATE fmt::fmt gridppo_flags)
target_link_options(progress_fuzzer PRIVATE -fsanitize=fuzzer)
