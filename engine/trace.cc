// Trace I/O with nlohmann-json: strict field checks (line + field in every message), and replay on a one-env
// GridBatch with StepEnv + EncodeObs so the terminal state is recorded before any reset. Both trace formats share
// the step fields; a task trace adds its header and "carrying".
#include "engine/trace.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "engine/actions.h"
#include "engine/cell.h"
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

TraceStep ParseStep(const Json& s, int k, int line, int obs_size, bool with_carrying) {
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
  if (with_carrying) {
    const Json& c = Field(s, "carrying", line);
    if (!c.is_null()) {
      if (!c.is_array() || c.size() != 3) Fail(line, fmt::format("{}.carrying must be null or [type, color, state]", at));
      std::array<uint8_t, 3> triple{};
      for (int i = 0; i < 3; ++i) {
        const int v = IntAt(c[i], fmt::format("{}.carrying[{}]", at, i), line);
        if (v < 0 || v > 255) Fail(line, fmt::format("{}.carrying[{}] = {} is outside 0..255", at, i, v));
        triple[i] = static_cast<uint8_t>(v);
      }
      step.carrying = triple;
    }
  }
  return step;
}

std::pair<int, int> PairAt(const Json& obj, const char* name, int line) {
  const Json& v = Field(obj, name, line);
  if (!v.is_array() || v.size() != 2) Fail(line, fmt::format("{} must be [x, y]", name));
  return {IntAt(v[0], fmt::format("{}[0]", name), line), IntAt(v[1], fmt::format("{}[1]", name), line)};
}

// A task trace's header: env_id -> task, the (width, height, 3) x-major grid -> cell codes, agent start, limits.
void ParseTaskHeader(const Json& j, int line, Trace& t) {
  const Json& env_id = Field(j, "env_id", line);
  if (!env_id.is_string()) Fail(line, "env_id must be a string");
  const std::optional<Task> task = TaskFromName(env_id.get<std::string>());
  if (!task || *task == Task::kRobotToExit) {
    Fail(line, fmt::format("env_id = {} is not a Minigrid task the engine knows", env_id.dump()));
  }
  t.task = task;
  const int size = Spec(*task).size;
  for (const char* name : {"width", "height"}) {
    const int v = IntAt(Field(j, name, line), name, line);
    if (v != size) Fail(line, fmt::format("{} = {} but {} is {}x{}", name, v, env_id.get<std::string>(), size, size));
  }
  const Json& grid = Field(j, "grid", line);
  if (!grid.is_array() || static_cast<int>(grid.size()) != size * size * 3) {
    Fail(line, fmt::format("grid must be an array of {} integers (width * height * 3)", size * size * 3));
  }
  t.initial = BorderedTaskLayout(size);
  for (int x = 0; x < size; ++x) {
    for (int y = 0; y < size; ++y) {
      const int k = (x * size + y) * 3;
      int v[3];
      for (int c = 0; c < 3; ++c) {
        v[c] = IntAt(grid[k + c], fmt::format("grid[{}]", k + c), line);
        if (v[c] < 0 || v[c] > 255) Fail(line, fmt::format("grid[{}] = {} is outside 0..255", k + c, v[c]));
      }
      const auto code = CellFromTriple(static_cast<uint8_t>(v[0]), static_cast<uint8_t>(v[1]), static_cast<uint8_t>(v[2]));
      if (!code) Fail(line, fmt::format("grid cell ({}, {}) = [{}, {}, {}] is not an object the engine models", x, y, v[0], v[1], v[2]));
      t.initial.Set(x, y, *code);
    }
  }
  const auto [ax, ay] = PairAt(j, "agent_start", line);
  if (ax < 1 || ay < 1 || ax > size - 2 || ay > size - 2 || !kCellTable[t.initial.At(ax, ay)].overlap) {
    Fail(line, fmt::format("agent_start = [{}, {}] is not a free inner cell", ax, ay));
  }
  const int dir = IntAt(Field(j, "agent_start_dir", line), "agent_start_dir", line);
  if (dir < 0 || dir > 3) Fail(line, fmt::format("agent_start_dir = {} is outside 0..3", dir));
  t.initial.agent_x = ax;
  t.initial.agent_y = ay;
  t.initial.agent_dir = dir;
  t.max_steps = IntAt(Field(j, "max_steps", line), "max_steps", line);
  if (t.max_steps < 1) Fail(line, fmt::format("max_steps = {} must be >= 1", t.max_steps));
  if (auto it = j.find("see_through_walls"); it != j.end()) {
    if (!it->is_boolean() || it->get<bool>() != Spec(*task).see_through_walls) {
      Fail(line, fmt::format("see_through_walls = {} but {} has {}", it->dump(), env_id.get<std::string>(),
                             Spec(*task).see_through_walls));
    }
  }
  if (auto it = j.find("agent_view_size"); it != j.end()) {
    t.view_size = IntAt(*it, "agent_view_size", line);
    if (t.view_size < EnvConfig::kMinViewSize || t.view_size > EnvConfig::kMaxViewSize || t.view_size % 2 == 0) {
      Fail(line, fmt::format("agent_view_size = {} must be odd and in [{}, {}]", t.view_size,
                             EnvConfig::kMinViewSize, EnvConfig::kMaxViewSize));
    }
  }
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

std::vector<uint8_t> ParseActions(const Json& j, int line) {
  std::vector<uint8_t> out;
  const Json& actions = Field(j, "actions", line);
  if (!actions.is_array()) Fail(line, "actions must be an array of integers");
  for (size_t k = 0; k < actions.size(); ++k) {
    if (!actions[k].is_number_integer()) {
      Fail(line, fmt::format("actions[{}] = {} is not an integer", k, actions[k].dump()));
    }
    const int64_t a = actions[k].get<int64_t>();
    if (a < 0 || a >= kNumActions) Fail(line, fmt::format("actions[{}] = {} is outside 0..{}", k, a, kNumActions - 1));
    out.push_back(static_cast<uint8_t>(a));
  }
  return out;
}

Trace ParseTaskTrace(Json& j, int line, Trace t) {
  ParseTaskHeader(j, line, t);
  t.actions = ParseActions(j, line);
  const int obs_size = t.view_size * t.view_size * 3;
  if (auto it = j.find("steps"); it != j.end()) {
    if (!it->is_array()) Fail(line, "steps must be an array");
    for (size_t k = 0; k < it->size(); ++k) {
      t.steps.push_back(ParseStep((*it)[k], static_cast<int>(k), line, obs_size, true));
    }
  }
  if (auto it = j.find("seeds"); it != j.end()) t.seeds_json = it->dump();
  j["steps"] = nullptr;  // keeps the key's place, so FormatTrace puts the engine's steps where they were
  t.header_json = j.dump();
  return t;
}

// Appends the compact form of one step, as nlohmann's dump() writes the object {obs, agent_pos, agent_dir, reward,
// terminated, truncated[, carrying]}; only the reward goes through nlohmann, for its exact float format.
void AppendStep(std::string& out, const TraceStep& s, bool with_carrying) {
  auto it = std::back_inserter(out);
  out += "{\"obs\":[";
  for (size_t i = 0; i < s.obs.size(); ++i) {
    if (i) out += ',';
    fmt::format_to(it, "{}", static_cast<int>(s.obs[i]));
  }
  fmt::format_to(it, "],\"agent_pos\":[{},{}],\"agent_dir\":{},\"reward\":", s.x, s.y, s.dir);
  out += Json(s.reward).dump();
  out += s.terminated ? ",\"terminated\":true" : ",\"terminated\":false";
  out += s.truncated ? ",\"truncated\":true" : ",\"truncated\":false";
  if (with_carrying) {
    if (s.carrying) {
      fmt::format_to(it, ",\"carrying\":[{},{},{}]", (*s.carrying)[0], (*s.carrying)[1], (*s.carrying)[2]);
    } else {
      out += ",\"carrying\":null";
    }
  }
  out += '}';
}

constexpr size_t kSinkChunk = size_t{1} << 16;

}  // namespace

EnvConfig TraceConfig(const Trace& trace) {
  EnvConfig c;
  if (trace.task) {
    c.task = *trace.task;
    c.max_steps = trace.max_steps;
    c.view_size = trace.view_size;
    return c.Resolved();
  }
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
  if (j.contains("env_id")) return ParseTaskTrace(j, line, std::move(t));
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
  t.actions = ParseActions(j, line);
  if (auto it = j.find("steps"); it != j.end()) {
    if (!it->is_array()) Fail(line, "steps must be an array");
    for (size_t k = 0; k < it->size(); ++k) {
      t.steps.push_back(ParseStep((*it)[k], static_cast<int>(k), line, config.ObsSize(), false));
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

void ReplaySteps(const Trace& trace, const std::function<void(const TraceStep&)>& on_step) {
  const EnvConfig config = TraceConfig(trace);
  GridBatch batch(config, 1, 0);
  if (trace.task) {
    batch.SetEnvTaskLayout(0, trace.initial);
  } else {
    Layout layout = EmptyLayout(config.size);
    for (auto [x, y] : trace.walls) layout.SetWall(x, y, true);
    batch.SetEnvLayout(0, layout);
  }
  TraceStep s;  // one state at a time, refilled in place
  s.obs.resize(config.ObsSize());
  auto snap = [&](double reward, bool terminated, bool truncated) -> const TraceStep& {
    EncodeObs(batch, 0, s.obs.data());
    s.x = batch.agent_x[0];
    s.y = batch.agent_y[0];
    s.dir = batch.agent_dir[0];
    s.reward = reward;
    s.terminated = terminated;
    s.truncated = truncated;
    s.carrying.reset();
    if (trace.task && batch.carrying[0] != kCellEmpty) s.carrying = kCellTable[batch.carrying[0]].triple;
    return s;
  };
  on_step(snap(0.0, false, false));
  for (uint8_t a : trace.actions) {
    const Transition t = StepEnv(batch, 0, a);
    on_step(snap(t.reward, t.terminated, t.truncated));
  }
}

std::vector<TraceStep> RunTrace(const Trace& trace) {
  std::vector<TraceStep> steps;
  steps.reserve(trace.actions.size() + 1);
  ReplaySteps(trace, [&](const TraceStep& s) { steps.push_back(s); });
  return steps;
}

TraceWriter::TraceWriter(const Trace& trace, Sink sink) : sink_(std::move(sink)), task_(trace.task.has_value()) {
  std::string& out = buffer_;
  if (task_) {
    // The header's fields in input order, "steps" (null in header_json) in its place: what j.dump() writes.
    const Json j = Json::parse(trace.header_json);
    std::string* part = &out;
    bool first = true;
    out += '{';
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!first) *part += ',';
      first = false;
      *part += Json(it.key()).dump();
      *part += ':';
      if (it.key() == "steps") {
        *part += '[';
        part = &tail_;
        *part += ']';
      } else {
        *part += it.value().dump();
      }
    }
    *part += '}';
    if (part == &out) {  // no "steps" key (header_json always has one): append it, as j["steps"] = ... would
      out.pop_back();
      out += first ? "\"steps\":[" : ",\"steps\":[";
      tail_ = "]}";
    }
    return;
  }
  out += "{\"id\":" + Json(trace.id).dump();
  if (trace.kind) out += ",\"kind\":" + Json(*trace.kind).dump();
  if (trace.see_through_walls) {
    out += *trace.see_through_walls ? ",\"see_through_walls\":true" : ",\"see_through_walls\":false";
  }
  auto it = std::back_inserter(out);
  out += ",\"walls\":[";
  for (size_t k = 0; k < trace.walls.size(); ++k) {
    if (k) out += ',';
    fmt::format_to(it, "[{},{}]", trace.walls[k].first, trace.walls[k].second);
  }
  out += "],\"actions\":[";
  for (size_t k = 0; k < trace.actions.size(); ++k) {
    if (k) out += ',';
    fmt::format_to(it, "{}", static_cast<int>(trace.actions[k]));
    if (out.size() >= kSinkChunk) Flush();
  }
  out += "],\"steps\":[";
  tail_ = "]";
  if (!trace.seeds_json.empty()) tail_ += ",\"seeds\":" + Json::parse(trace.seeds_json).dump();
  tail_ += '}';
}

void TraceWriter::Step(const TraceStep& step) {
  if (!first_step_) buffer_ += ',';
  first_step_ = false;
  AppendStep(buffer_, step, task_);
  if (buffer_.size() >= kSinkChunk) Flush();
}

void TraceWriter::End() {
  buffer_ += tail_;
  Flush();
}

void TraceWriter::Flush() {
  sink_(buffer_);
  buffer_.clear();
}

std::string FormatTrace(const Trace& trace) {
  std::string line;
  TraceWriter w(trace, [&](std::string_view piece) { line += piece; });
  for (const TraceStep& s : trace.steps) w.Step(s);
  w.End();
  return line;
}

}  // namespace gridppo::engine
