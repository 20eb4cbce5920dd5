// Trace I/O with nlohmann-json: strict field checks (line + field in every message), and replay on a one-env
// GridBatch with StepEnv + EncodeObs so the terminal state is recorded before any reset.
#include "engine/trace.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/actions.h"
#include "engine/grid_batch.h"
#include "engine/obs_encoder.h"
#include "engine/step.h"

namespace gridppo::engine {
namespace {

using Json = nlohmann::ordered_json;

[[noreturn]] void Fail(int line, const std::string& what) { throw TraceError(fmt::format("line {}: {}", line, what)); }

const Json& Field(const Json& obj, const char* name, int line) {
  auto it = obj.find(name);
  if (it == obj.end()) Fail(line, fmt::format("missing field \"{}\"", name));
  return *it;
}

int IntAt(const Json& v, const std::string& where, int line) {
  if (!v.is_number_integer()) Fail(line, fmt::format("{} = {} is not an integer", where, v.dump()));
  const auto i = v.get<int64_t>();
  if (i < -1000000 || i > 1000000) Fail(line, fmt::format("{} = {} is out of range", where, i));
  return static_cast<int>(i);
}

TraceStep ParseStep(const Json& s, int k, int line, int obs_size) {
  const std::string at = fmt::format("steps[{}]", k);
  if (!s.is_object()) Fail(line, fmt::format("{} must be an object", at));
  TraceStep step;
  const Json& obs = Field(s, "obs", line);
  if (!obs.is_array() || static_cast<int>(obs.size()) != obs_size) {
    Fail(line, fmt::format("{}.obs must be an array of {} integers", at, obs_size));
  }
  step.obs.reserve(obs_size);
  for (int i = 0; i < obs_size; ++i) {
    const int v = IntAt(obs[i], fmt::format("{}.obs[{}]", at, i), line);
    if (v < 0 || v > 255) Fail(line, fmt::format("{}.obs[{}] = {} is outside 0..255", at, i, v));
    step.obs.push_back(static_cast<uint8_t>(v));
  }
  const Json& pos = Field(s, "agent_pos", line);
  if (!pos.is_array() || pos.size() != 2) Fail(line, fmt::format("{}.agent_pos must be [x, y]", at));
  step.x = IntAt(pos[0], at + ".agent_pos[0]", line);
  step.y = IntAt(pos[1], at + ".agent_pos[1]", line);
  step.dir = IntAt(Field(s, "agent_dir", line), at + ".agent_dir", line);
  const Json& reward = Field(s, "reward", line);
  if (!reward.is_number()) Fail(line, fmt::format("{}.reward must be a number", at));
  step.reward = reward.get<double>();
  for (auto [name, dst] : {std::pair{"terminated", &step.terminated}, std::pair{"truncated", &step.truncated}}) {
    const Json& b = Field(s, name, line);
    if (!b.is_boolean()) Fail(line, fmt::format("{}.{} must be true or false", at, name));
    *dst = b.get<bool>();
  }
  return step;
}

// A trace nests four levels deep ({"steps": [{"obs": [...]}]}); nlohmann parses any depth without recursion, but
// printing a value (dump(), used in error messages and for "seeds") recurses, so a line nested 100k deep would
// overflow the stack. Counted outside strings, before parsing.
constexpr int kMaxNesting = 32;

int NestingDepth(std::string_view text) {
  int depth = 0, max_depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      max_depth = std::max(max_depth, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return max_depth;
}

}  // namespace

EnvConfig TraceConfig(const Trace& trace) {
  EnvConfig c;
  c.see_through_walls = trace.see_through_walls.value_or(true);
  return c;
}

Trace ParseTraceLine(std::string_view text, int line, const EnvConfig& config) {
  if (NestingDepth(text) > kMaxNesting) {
    Fail(line, fmt::format("malformed JSON: nested deeper than {} levels", kMaxNesting));
  }
  Json j;
  try {
    j = Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    Fail(line, fmt::format("malformed JSON: {}", e.what()));
  }
  if (!j.is_object()) Fail(line, "malformed JSON: a trace must be an object");
  Trace t;
  const Json& id = Field(j, "id", line);
  if (!id.is_string()) Fail(line, "id must be a string");
  t.id = id.get<std::string>();
  if (auto it = j.find("kind"); it != j.end()) {
    if (!it->is_string()) Fail(line, "kind must be a string");
    t.kind = it->get<std::string>();
  }
  if (auto it = j.find("see_through_walls"); it != j.end()) {
    if (!it->is_boolean()) Fail(line, fmt::format("see_through_walls = {} must be true or false", it->dump()));
    t.see_through_walls = it->get<bool>();
  }
  const int lo = 1, hi = config.size - 2;
  const Json& walls = Field(j, "walls", line);
  if (!walls.is_array()) Fail(line, "walls must be an array of [x, y] pairs");
  for (size_t k = 0; k < walls.size(); ++k) {
    const Json& w = walls[k];
    if (!w.is_array() || w.size() != 2 || !w[0].is_number_integer() || !w[1].is_number_integer()) {
      Fail(line, fmt::format("walls[{}] = {} must be a pair of integers [x, y]", k, w.dump()));
    }
    const int64_t x = w[0].get<int64_t>(), y = w[1].get<int64_t>();
    if (x < lo || x > hi || y < lo || y > hi) {
      Fail(line, fmt::format("walls[{}] = [{}, {}] is outside {}..{}", k, x, y, lo, hi));
    }
    if (x == 1 && y == 1) Fail(line, fmt::format("walls[{}] = [{}, {}] is on the start", k, x, y));
    if (x == hi && y == hi) Fail(line, fmt::format("walls[{}] = [{}, {}] is on the goal", k, x, y));
    t.walls.emplace_back(static_cast<int>(x), static_cast<int>(y));
  }
  const Json& actions = Field(j, "actions", line);
  if (!actions.is_array()) Fail(line, "actions must be an array of integers");
  for (size_t k = 0; k < actions.size(); ++k) {
    if (!actions[k].is_number_integer()) {
      Fail(line, fmt::format("actions[{}] = {} is not an integer", k, actions[k].dump()));
    }
    const int64_t a = actions[k].get<int64_t>();
    if (a < 0 || a >= kNumActions) Fail(line, fmt::format("actions[{}] = {} is outside 0..{}", k, a, kNumActions - 1));
    t.actions.push_back(static_cast<uint8_t>(a));
  }
  if (auto it = j.find("steps"); it != j.end()) {
    if (!it->is_array()) Fail(line, "steps must be an array");
    for (size_t k = 0; k < it->size(); ++k) {
      t.steps.push_back(ParseStep((*it)[k], static_cast<int>(k), line, config.ObsSize()));
    }
  }
  if (auto it = j.find("seeds"); it != j.end()) t.seeds_json = it->dump();
  return t;
}

std::vector<Trace> ParseTraces(std::istream& in, const EnvConfig& config) {
  std::vector<Trace> traces;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    traces.push_back(ParseTraceLine(text, line, config));
  }
  return traces;
}

std::vector<Trace> ReadTraceFile(const std::string& path, const EnvConfig& config) {
  std::ifstream in(path);
  if (!in) throw TraceError(fmt::format("cannot open trace file '{}'", path));
  return ParseTraces(in, config);
}

std::vector<TraceStep> RunTrace(const Trace& trace) {
  const EnvConfig config = TraceConfig(trace);
  GridBatch batch(config, 1, 0);
  Layout layout = EmptyLayout(config.size);
  for (auto [x, y] : trace.walls) layout.SetWall(x, y, true);
  batch.SetEnvLayout(0, layout);
  auto snap = [&](double reward, bool terminated, bool truncated) {
    TraceStep s;
    s.obs.resize(config.ObsSize());
    EncodeObs(batch, 0, s.obs.data());
    s.x = batch.agent_x[0];
    s.y = batch.agent_y[0];
    s.dir = batch.agent_dir[0];
    s.reward = reward;
    s.terminated = terminated;
    s.truncated = truncated;
    return s;
  };
  std::vector<TraceStep> steps;
  steps.reserve(trace.actions.size() + 1);
  steps.push_back(snap(0.0, false, false));
  for (uint8_t a : trace.actions) {
    const Transition t = StepEnv(batch, 0, a);
    steps.push_back(snap(t.reward, t.terminated, t.truncated));
  }
  return steps;
}

std::string FormatTrace(const Trace& trace) {
  Json j;
  j["id"] = trace.id;
  if (trace.kind) j["kind"] = *trace.kind;
  if (trace.see_through_walls) j["see_through_walls"] = *trace.see_through_walls;
  Json walls = Json::array();
  for (auto [x, y] : trace.walls) walls.push_back({x, y});
  j["walls"] = walls;
  Json actions = Json::array();
  for (uint8_t a : trace.actions) actions.push_back(static_cast<int>(a));
  j["actions"] = actions;
  Json steps = Json::array();
  for (const TraceStep& s : trace.steps) {
    Json js;
    Json obs = Json::array();
    for (uint8_t v : s.obs) obs.push_back(static_cast<int>(v));
    js["obs"] = obs;
    js["agent_pos"] = {s.x, s.y};
    js["agent_dir"] = s.dir;
    js["reward"] = s.reward;
    js["terminated"] = s.terminated;
    js["truncated"] = s.truncated;
    steps.push_back(js);
  }
  j["steps"] = steps;
  if (!trace.seeds_json.empty()) j["seeds"] = Json::parse(trace.seeds_json);
  return j.dump();
}

}  // namespace gridppo::engine
