// libFuzzer: arbitrary bytes -> ParseTraces (JSONL traces) -> for every accepted trace, FormatTrace -> ParseTraceLine
// must give the same trace back, and RunTrace must replay it. Any crash, sanitizer report or trap is a bug; a
// TraceError is the expected answer to bad input.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "engine/trace.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gridppo::engine;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  std::vector<Trace> traces;
  try {
    traces = ParseTraces(in);
  } catch (const TraceError&) {
    return 0;
  }
  for (const Trace& t : traces) {
    const std::string line = FormatTrace(t);
    const Trace back = ParseTraceLine(line, 1);  // a formatted trace is always valid
    if (back.id != t.id || back.walls != t.walls || back.actions != t.actions || back.steps != t.steps) {
      __builtin_trap();
    }
    if (t.actions.size() <= 2000) (void)RunTrace(t);
  }
  return 0;
}
