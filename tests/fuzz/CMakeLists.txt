# libFuzzer harnesses for the three parsers that read user files: traces (engine), configs and checkpoints (ppo).
# Built only with -DGRIDPPO_BUILD_FUZZERS=ON and clang; the top-level file then compiles every gridppo library with
# -fsanitize=fuzzer-no-link,address,undefined. Run them with tools/fuzz TARGET SECONDS.
foreach(name trace config checkpoint)
  add_executable(${name}_fuzzer ${name}_fuzzer.cc)
  target_link_libraries(${name}_fuzzer PRIVATE gridppo::ppo gridppo_flags)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()
