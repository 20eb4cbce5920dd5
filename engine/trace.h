// Golden trace format (FORMAT.md in the golden data): JSONL text -> ParseTraces -> Trace (walls, actions, recorded
// steps) -> RunTrace (the engine's own steps) -> FormatTrace -> one JSONL line in the same format.
#pragma once
#include <cstdint>
#include <istream>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/env_config.h"

namespace gridppo::engine {

// A malformed trace file; the message names the line and the field, e.g.
// "line 3: walls[2] = [9, 4] is outside 1..8".
class TraceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TraceStep {
  std::vector<uint8_t> obs;  // [view * view * 3], flat (i * view + j) * 3 + c
  int x = 0, y = 0, dir = 0;
  double reward = 0.0;
  bool terminated = false, truncated = false;
  bool operator==(const TraceStep&) const = default;
};

struct Trace {
  std::string id;
  std::optional<std::string> kind;
  std::optional<bool> see_through_walls;  // absent means true (the study's mode)
  std::vector<std::pair<int, int>> walls;  // inner wall cells [x, y]
  std::vector<uint8_t> actions;
  std::vector<TraceStep> steps;            // empty when the line has no "steps"
  std::string seeds_json;                  // the "seeds" object verbatim (compact JSON), empty when absent
};

// The trace format fixes the study's 10x10 grid; see_through_walls is taken from the trace.
EnvConfig TraceConfig(const Trace& trace);

// One line; throws TraceError("line <line_number>: ...").
Trace ParseTraceLine(std::string_view line, int line_number, const EnvConfig& config = EnvConfig{});
// Every non-blank line of the stream.
std::vector<Trace> ParseTraces(std::istream& in, const EnvConfig& config = EnvConfig{});
// Throws TraceError naming the path when it cannot be opened.
std::vector<Trace> ReadTraceFile(const std::string& path, const EnvConfig& config = EnvConfig{});

// Replays walls + actions on the engine (no auto-reset; stepping past the end of an episode behaves like a bare
// Minigrid env) and returns the states after reset and after every action.
std::vector<TraceStep> RunTrace(const Trace& trace);

// One compact JSONL line (no newline): id, kind, see_through_walls (when present), walls, actions, steps, seeds.
std::string FormatTrace(const Trace& trace);

}  // namespace gridppo::engine
