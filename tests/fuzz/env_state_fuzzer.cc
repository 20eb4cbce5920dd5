// libFuzzer: arbitrary bytes -> a restored engine state (what a checkpoint's env.* columns become) ->
// engine::FindStateError -> when it passes, BFS and steps (env_state_input.h). Traps when an accepted state reads
// out of bounds (ASan/UBSan) or stepping it leaves the domain.
#include <cstddef>
#include <cstdint>

#include "env_state_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (!gridppo::fuzz::RunEnvStateInput(data, size)) __builtin_trap();
  return 0;
}
