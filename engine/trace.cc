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
#include "engine/mission.h"
#include "engine/obs_encoder.h"
#include "engine/cell_kernel.h"
#include "engine/step.h"
#include "engine/base/json_dom.h"

namespace gridppo::engine {
namespace {

using Json = nlohmann::ordered_json;

// line 0: a state read on its own (ParseTaskState), whose messages carry no line.
[[noreturn]] void Fail(int line, const std::string& what) {
  throw TraceError(line > 0 ? fmt::format("line {}: {}", line, what) : what);
}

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

// [type, colour, state] with every value in 0..255.
Triple TripleAt(const Json& c, const std::string& where, int line) {
  if (!c.is_array() || c.size() != 3) Fail(line, fmt::format("{} must be [type, color, state]", where));
  Triple triple{};
  for (int i = 0; i < 3; ++i) {
    const int v = IntAt(c[i], fmt::format("{}[{}]", where, i), line);
    if (v < 0 || v > 255) Fail(line, fmt::format("{}[{}] = {} is outside 0..255", where, i, v));
    triple[i] = static_cast<uint8_t>(v);
  }
  return triple;
}
// null, or a triple.
std::optional<Triple> OptionalTriple(const Json& c, const std::string& where, int line) {
  if (c.is_null()) return std::nullopt;
  if (!c.is_array() || c.size() != 3) Fail(line, fmt::format("{} must be null or [type, color, state]", where));
  return TripleAt(c, where, line);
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
    step.carrying = OptionalTriple(Field(s, "carrying", line), at + ".carrying", line);
    if (auto it = s.find("carrying_contains"); it != s.end()) {
      step.carries_box = true;
      step.carrying_contains = OptionalTriple(*it, at + ".carrying_contains", line);
    }
    if (auto it = s.find("obstacles"); it != s.end()) {
      if (!it->is_array() || it->size() > kMaxObstacles) {
        Fail(line, fmt::format("{}.obstacles must be an array of at most {} [x, y] pairs", at, kMaxObstacles));
      }
      for (size_t i = 0; i < it->size(); ++i) {
        const Json& p = (*it)[i];
        const std::string where = fmt::format("{}.obstacles[{}]", at, i);
        if (!p.is_array() || p.size() != 2) Fail(line, fmt::format("{} must be [x, y]", where));
        const int x = IntAt(p[0], where + "[0]", line), y = IntAt(p[1], where + "[1]", line);
        if (x < 0 || y < 0 || x >= kMaxGridSide || y >= kMaxGridSide) {
          Fail(line, fmt::format("{} = [{}, {}] is outside the grid", where, x, y));
        }
        step.obstacles.push_back({static_cast<uint8_t>(x), static_cast<uint8_t>(y)});
      }
    }
  }
  return step;
}

// The code of an object a state names, or a message for one the engine does not model.
uint8_t CodeOf(const Triple& t, const std::string& where, int line) {
  const auto code = CellFromTriple(t[0], t[1], t[2]);
  if (!code) Fail(line, fmt::format("{} = [{}, {}, {}] is not an object the engine models", where, t[0], t[1], t[2]));
  return *code;
}
// A box's content: a key or a ball (null: nothing).
uint8_t ContentOf(const std::optional<Triple>& t, const std::string& where, int line) {
  if (!t) return kCellEmpty;
  const uint8_t code = CodeOf(*t, where, line);
  if (!IsKeyCell(code) && !IsBallCell(code)) {
    Fail(line, fmt::format("{} = [{}, {}, {}]: a box can hold a key or a ball here", where, (*t)[0], (*t)[1], (*t)[2]));
  }
  return code;
}

std::pair<int, int> PosAt(const Json& v, const std::string& where, int line, const TaskLayout& l) {
  if (!v.is_array() || v.size() != 2) Fail(line, fmt::format("{} must be [x, y]", where));
  const int x = IntAt(v[0], where + "[0]", line), y = IntAt(v[1], where + "[1]", line);
  if (!l.Inside(x, y)) Fail(line, fmt::format("{} = [{}, {}] is outside the {}x{} grid", where, x, y, l.width, l.height));
  return {x, y};
}

// env_extras[name] for the family's rules: a position ([x, y]) or an object reference ({"pos", "obj"}: the object at
// pos, which must look like obj; pos null for an object that is not in the grid).
struct ExtraRef {
  bool in_grid;
  int x, y;
};
ExtraRef ExtraAt(const Json& extras, const char* name, int line, const TaskLayout& l, bool object) {
  const std::string where = fmt::format("env_extras.{}", name);
  auto it = extras.find(name);
  if (it == extras.end()) Fail(line, fmt::format("{} is missing (the task's step reads it)", where));
  if (!object) {
    const auto [x, y] = PosAt(*it, where, line, l);
    return {true, x, y};
  }
  if (!it->is_object()) Fail(line, fmt::format("{} must be {{\"pos\": [x, y], \"obj\": [type, color, state]}}", where));
  const Triple obj = TripleAt(Field(*it, "obj", line), where + ".obj", line);
  const Json& pos = Field(*it, "pos", line);
  if (pos.is_null()) return {false, 0, 0};
  const auto [x, y] = PosAt(pos, where + ".pos", line, l);
  if (kCellTable[l.At(x, y)].triple != obj) {
    Fail(line, fmt::format("{}.obj = [{}, {}, {}] is not the object at [{}, {}]", where, obj[0], obj[1], obj[2], x, y));
  }
  return {true, x, y};
}

void SetPos(uint8_t& px, uint8_t& py, ExtraRef r) {
  px = static_cast<uint8_t>(r.x);
  py = static_cast<uint8_t>(r.y);
}

// The TaskState fields a family's rules read, from env_extras (FORMAT_SUITE.md lists them per family).
void ParseExtras(const Json& j, int line, Task task, TaskLayout& l) {
  static const Json kNone = Json::object();
  auto it = j.find("env_extras");
  const Json& extras = it == j.end() ? kNone : *it;
  if (!extras.is_object()) Fail(line, "env_extras must be an object");
  TaskState& s = l.state;
  switch (FamilyOf(task)) {
    case Family::kGoToDoor:
    case Family::kGoToObject: SetPos(s.target_x, s.target_y, ExtraAt(extras, "target_pos", line, l, false)); break;
    case Family::kPutNear:
      SetPos(s.target_x, s.target_y, ExtraAt(extras, "target_pos", line, l, false));
      SetPos(s.other_x, s.other_y, ExtraAt(extras, "move_pos", line, l, false));
      break;
    case Family::kMemory:
      SetPos(s.target_x, s.target_y, ExtraAt(extras, "success_pos", line, l, false));
      SetPos(s.other_x, s.other_y, ExtraAt(extras, "failure_pos", line, l, false));
      break;
    case Family::kRedBlueDoors: {
      const ExtraRef red = ExtraAt(extras, "red_door", line, l, true), blue = ExtraAt(extras, "blue_door", line, l, true);
      if (!red.in_grid || !blue.in_grid) Fail(line, "env_extras.red_door and blue_door must be in the grid");
      SetPos(s.target_x, s.target_y, red);
      SetPos(s.other_x, s.other_y, blue);
      break;
    }
    case Family::kUnlock: {
      const ExtraRef door = ExtraAt(extras, "door", line, l, true);
      if (!door.in_grid) Fail(line, "env_extras.door must be in the grid");
      SetPos(s.target_x, s.target_y, door);
      break;
    }
    case Family::kKeyCorridor:
    case Family::kUnlockPickup:
    case Family::kBlockedUnlockPickup:
    case Family::kObstructedMaze: {
      const ExtraRef obj = ExtraAt(extras, "obj", line, l, true);
      const Triple look = TripleAt(extras["obj"]["obj"], "env_extras.obj.obj", line);
      // Not in the grid: in the agent's hands if it holds what obj looks like, else gone.
      if (obj.in_grid) {
        SetPos(s.target_x, s.target_y, obj);
      } else {
        s.target_x = l.carrying != kCellEmpty && kCellTable[l.carrying].triple == look ? kTargetCarried : kTargetGone;
        s.target_y = 0;
      }
      // The mission names the object to pick up.
      if (look[0] != s.mission[0] || look[1] != s.mission[1]) {
        Fail(line, fmt::format("mission = \"{}\" does not name env_extras.obj [{}, {}, {}]", MissionText(task, s),
                               look[0], look[1], look[2]));
      }
      break;
    }
    case Family::kDynamicObstacles: {
      auto ob = extras.find("obstacles");
      const int n = Spec(task).params.count;
      if (ob == extras.end() || !ob->is_array() || static_cast<int>(ob->size()) != n) {
        Fail(line, fmt::format("env_extras.obstacles must list the task's {} balls", n));
      }
      for (int i = 0; i < n; ++i) {
        const std::string where = fmt::format("env_extras.obstacles[{}]", i);
        const Json& o = (*ob)[i];
        if (!o.is_object()) Fail(line, fmt::format("{} must be {{\"pos\": [x, y], \"obj\": [6, color, 0]}}", where));
        const auto [x, y] = PosAt(Field(o, "pos", line), where + ".pos", line, l);
        if (!IsBallCell(l.At(x, y))) Fail(line, fmt::format("{}.pos = [{}, {}] holds no ball", where, x, y));
        s.obstacles[i] = {static_cast<uint8_t>(x), static_cast<uint8_t>(y)};
      }
      break;
    }
    default: break;  // the rest read nothing beyond the grid (goal_pos is informational)
  }
}

// The header fields of a Minigrid state for `task` -> TaskLayout (grid, objects, agent, carrying, mission, extras).
TaskLayout ParseStateFields(const Json& j, int line, Task task) {
  const TaskSpec& spec = Spec(task);
  const std::string id(spec.name);
  const int w = spec.width, h = spec.height;
  for (auto [name, want] : {std::pair{"width", w}, std::pair{"height", h}}) {
    if (auto it = j.find(name); it != j.end()) {
      const int v = IntAt(*it, name, line);
      if (v != want) Fail(line, fmt::format("{} = {} but {} is {}x{}", name, v, id, w, h));
    }
  }
  const Json& grid = Field(j, "grid", line);
  if (!grid.is_array() || static_cast<int>(grid.size()) != w * h * 3) {
    Fail(line, fmt::format("grid must be an array of {} integers (width * height * 3)", w * h * 3));
  }
  TaskLayout l = BlankTaskLayout(w, h);
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) {
      const int k = (x * h + y) * 3;
      Triple v{};
      for (int c = 0; c < 3; ++c) {
        const int b = IntAt(grid[k + c], fmt::format("grid[{}]", k + c), line);
        if (b < 0 || b > 255) Fail(line, fmt::format("grid[{}] = {} is outside 0..255", k + c, b));
        v[c] = static_cast<uint8_t>(b);
      }
      l.Set(x, y, CodeOf(v, fmt::format("grid cell ({}, {})", x, y), line));
    }
  }
  // "objects": the boxes' contents (Box.encode leaves them out of the grid); every row must agree with the grid.
  if (auto it = j.find("objects"); it != j.end()) {
    if (!it->is_array()) Fail(line, "objects must be an array of [x, y, type, color, state, contains]");
    for (size_t k = 0; k < it->size(); ++k) {
      const Json& o = (*it)[k];
      const std::string where = fmt::format("objects[{}]", k);
      if (!o.is_array() || o.size() != 6) Fail(line, fmt::format("{} must be [x, y, type, color, state, contains]", where));
      const auto [x, y] = PosAt(Json::array({o[0], o[1]}), where, line, l);
      const Triple t = TripleAt(Json::array({o[2], o[3], o[4]}), where, line);
      if (kCellTable[l.At(x, y)].triple != t) {
        Fail(line, fmt::format("{} = [{}, {}, {}] at [{}, {}] is not what the grid holds there", where, t[0], t[1], t[2], x, y));
      }
      const std::optional<Triple> contains = OptionalTriple(o[5], where + "[5]", line);
      if (contains && !IsBoxCell(l.At(x, y))) Fail(line, fmt::format("{} holds an object but is not a box", where));
      if (IsBoxCell(l.At(x, y))) l.Set(x, y, BoxCell(CellColor(l.At(x, y)), ContentOf(contains, where + "[5]", line)));
    }
  }
  // agent_start / agent_start_dir in a trace header; agent_pos / agent_dir in a live state.
  const char* pos_key = j.contains("agent_start") ? "agent_start" : "agent_pos";
  const char* dir_key = j.contains("agent_start_dir") ? "agent_start_dir" : "agent_dir";
  const Json& pos = Field(j, pos_key, line);
  if (!pos.is_array() || pos.size() != 2) Fail(line, fmt::format("{} must be [x, y]", pos_key));
  const int ax = IntAt(pos[0], fmt::format("{}[0]", pos_key), line), ay = IntAt(pos[1], fmt::format("{}[1]", pos_key), line);
  if (!l.Inside(ax, ay) || ax < 1 || ay < 1 || ax > w - 2 || ay > h - 2 || !kCellTable[l.At(ax, ay)].overlap) {
    Fail(line, fmt::format("{} = [{}, {}] is not a free inner cell", pos_key, ax, ay));
  }
  const int dir = IntAt(Field(j, dir_key, line), dir_key, line);
  if (dir < 0 || dir > 3) Fail(line, fmt::format("{} = {} is outside 0..3", dir_key, dir));
  l.agent_x = ax;
  l.agent_y = ay;
  l.agent_dir = dir;
  if (auto it = j.find("carrying"); it != j.end()) {
    const std::optional<Triple> c = OptionalTriple(*it, "carrying", line);
    if (c) {
      uint8_t code = CodeOf(*c, "carrying", line);
      if (!kCellTable[code].pickup) Fail(line, fmt::format("carrying = [{}, {}, {}] cannot be carried", (*c)[0], (*c)[1], (*c)[2]));
      if (IsBoxCell(code)) {
        std::optional<Triple> contains;
        if (auto ct = j.find("carrying_contains"); ct != j.end()) contains = OptionalTriple(*ct, "carrying_contains", line);
        code = BoxCell(CellColor(code), ContentOf(contains, "carrying_contains", line));
      }
      l.carrying = code;
    }
  }
  // The mission: its ints are what MissionText turns back into the same string.
  if (auto it = j.find("mission"); it != j.end()) {
    if (!it->is_string()) Fail(line, "mission must be a string");
    const auto ints = MissionFromText(task, it->get<std::string>());
    if (!ints) Fail(line, fmt::format("mission = {} is not a mission of {}", it->dump(), id));
    l.state.mission = *ints;
  } else if (FamilyKeepsState(spec.family) && MissionKind(spec.family) != "fixed") {
    Fail(line, fmt::format("missing field \"mission\" ({} has a mission per episode)", id));
  }
  ParseExtras(j, line, task, l);
  return l;
}

// A task trace's header: env_id -> task, then the state fields, the limits and the view.
void ParseTaskHeader(const Json& j, int line, Trace& t) {
  const Json& env_id = Field(j, "env_id", line);
  if (!env_id.is_string()) Fail(line, "env_id must be a string");
  const std::optional<Task> task = TaskFromName(env_id.get<std::string>());
  if (!task || *task == Task::kRobotToExit) {
    Fail(line, fmt::format("env_id = {} is not a Minigrid task the engine knows", env_id.dump()));
  }
  t.task = task;
  for (const char* name : {"width", "height"}) Field(j, name, line);
  t.initial = ParseStateFields(j, line, *task);
  if (t.initial.carrying != kCellEmpty) Fail(line, "carrying: a trace starts with empty hands");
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
  if (auto it = j.find("steps"); it != j.end()) support::Teardown(*it);  // the assignment then frees an empty array
  j["steps"] = nullptr;  // keeps the key's place, so FormatTrace puts the engine's steps where they were
  t.header_json = j.dump();
  return t;
}

// Appends the compact form of one step, as nlohmann's dump() writes the object {obs, agent_pos, agent_dir, reward,
// terminated, truncated[, carrying[, carrying_contains][, obstacles]]}; only the reward goes through nlohmann, for
// its exact float format.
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
  auto triple = [&](const char* key, const std::optional<Triple>& t) {
    if (t) {
      fmt::format_to(it, ",\"{}\":[{},{},{}]", key, (*t)[0], (*t)[1], (*t)[2]);
    } else {
      fmt::format_to(it, ",\"{}\":null", key);
    }
  };
  if (with_carrying) {
    triple("carrying", s.carrying);
    if (s.carries_box) triple("carrying_contains", s.carrying_contains);
    if (!s.obstacles.empty()) {
      out += ",\"obstacles\":[";
      for (size_t i = 0; i < s.obstacles.size(); ++i) {
        fmt::format_to(it, "{}[{},{}]", i ? "," : "", s.obstacles[i][0], s.obstacles[i][1]);
      }
      out += ']';
    }
  }
  out += '}';
}

constexpr size_t kSinkChunk = size_t{1} << 16;

}  // namespace

TaskLayout ParseTaskState(std::string_view text, Task task) {
  if (task == Task::kRobotToExit) throw TraceError("RobotToExit has no Minigrid state");
  if (NestingDepth(text) > kMaxNesting) {
    throw TraceError(fmt::format("malformed JSON: nested deeper than {} levels", kMaxNesting));
  }
  support::OwnedJson<Json> owned;  // freed without allocating, whatever way this ends (engine/base/json_dom.h)
  Json& j = owned.value;
  try {
    support::ParseInto(j, text.begin(), text.end(), kMaxNesting);
  } catch (const Json::parse_error& e) {
    throw TraceError(fmt::format("malformed JSON: {}", e.what()));
  }
  if (!j.is_object()) throw TraceError("malformed JSON: a state must be an object");
  return ParseStateFields(j, 0, task);
}

std::string FormatTaskState(Task task, const TaskLayout& l) {
  auto triple = [](uint8_t code) {
    const Triple& t = kCellTable[code].triple;
    return Json::array({t[0], t[1], t[2]});
  };
  auto pos = [](int x, int y) { return Json::array({x, y}); };
  auto ref = [&](int x, int y, bool in_grid, uint8_t code) {
    Json r;
    r["pos"] = in_grid ? pos(x, y) : Json(nullptr);
    r["obj"] = triple(code);
    return r;
  };
  Json j;
  j["env_id"] = std::string(TaskName(task));
  j["width"] = l.width;
  j["height"] = l.height;
  Json grid = Json::array(), objects = Json::array();
  for (int x = 0; x < l.width; ++x) {
    for (int y = 0; y < l.height; ++y) {
      const uint8_t code = l.At(x, y);
      for (uint8_t b : kCellTable[code].triple) grid.push_back(b);
      if (code == kCellEmpty || code == kCellWall) continue;
      const Json contains = IsBoxCell(code) && BoxContent(code) != kCellEmpty ? triple(BoxContent(code)) : Json(nullptr);
      const Triple& t = kCellTable[code].triple;
      objects.push_back(Json::array({x, y, t[0], t[1], t[2], contains}));
    }
  }
  j["grid"] = std::move(grid);
  j["objects"] = std::move(objects);
  j["agent_pos"] = pos(l.agent_x, l.agent_y);
  j["agent_dir"] = l.agent_dir;
  j["carrying"] = l.carrying == kCellEmpty ? Json(nullptr) : triple(l.carrying);
  if (IsBoxCell(l.carrying)) {
    j["carrying_contains"] = BoxContent(l.carrying) == kCellEmpty ? Json(nullptr) : triple(BoxContent(l.carrying));
  }
  j["mission"] = MissionText(task, l.state);
  const TaskState& s = l.state;
  const auto& m = s.mission;
  Json extras = Json::object();
  auto target_ref = [&] {
    const bool in_grid = s.target_x != kTargetCarried && s.target_x != kTargetGone;
    const uint8_t code = in_grid ? l.At(s.target_x, s.target_y)
                         : s.target_x == kTargetCarried ? l.carrying
                                                        : kCellEmpty;
    Json r = ref(s.target_x, s.target_y, in_grid, code);
    if (!in_grid && s.target_x == kTargetGone) {  // what the object looked like: the mission's type and colour
      r["obj"] = Json::array({m[0], m[1], 0});
    }
    return r;
  };
  switch (FamilyOf(task)) {
    case Family::kFetch:
      extras["targetType"] = std::string(ObjectName(m[0]));
      extras["targetColor"] = std::string(ColorName(m[1]));
      break;
    case Family::kGoToDoor:
      extras["target_pos"] = pos(s.target_x, s.target_y);
      extras["target_color"] = std::string(ColorName(m[1]));
      break;
    case Family::kGoToObject:
      extras["targetType"] = std::string(ObjectName(m[0]));
      extras["target_color"] = std::string(ColorName(m[1]));
      extras["target_pos"] = pos(s.target_x, s.target_y);
      break;
    case Family::kPutNear:
      extras["move_type"] = std::string(ObjectName(m[0]));
      extras["moveColor"] = std::string(ColorName(m[1]));
      extras["move_pos"] = pos(s.other_x, s.other_y);
      extras["target_type"] = std::string(ObjectName(m[2]));
      extras["target_color"] = std::string(ColorName(m[3]));
      extras["target_pos"] = pos(s.target_x, s.target_y);
      break;
    case Family::kRedBlueDoors:
      extras["red_door"] = ref(s.target_x, s.target_y, true, l.At(s.target_x, s.target_y));
      extras["blue_door"] = ref(s.other_x, s.other_y, true, l.At(s.other_x, s.other_y));
      break;
    case Family::kMemory:
      extras["success_pos"] = pos(s.target_x, s.target_y);
      extras["failure_pos"] = pos(s.other_x, s.other_y);
      break;
    case Family::kUnlock: extras["door"] = ref(s.target_x, s.target_y, true, l.At(s.target_x, s.target_y)); break;
    case Family::kKeyCorridor:
    case Family::kUnlockPickup:
    case Family::kBlockedUnlockPickup:
    case Family::kObstructedMaze: extras["obj"] = target_ref(); break;
    case Family::kDynamicObstacles: {
      Json list = Json::array();
      for (int i = 0; i < Spec(task).params.count; ++i) {
        const int x = s.obstacles[i][0], y = s.obstacles[i][1];
        list.push_back(ref(x, y, true, l.At(x, y)));
      }
      extras["obstacles"] = std::move(list);
      break;
    }
    default: break;
  }
  j["env_extras"] = std::move(extras);
  return j.dump();
}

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
  // A line may hold millions of actions and steps: the tree is freed without allocating, whatever way this ends,
  // std::bad_alloc half-way through the parse included (engine/base/json_dom.h).
  support::OwnedJson<Json> owned;
  Json& j = owned.value;
  try {
    support::ParseInto(j, text.begin(), text.end(), kMaxNesting);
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
  const Json& walls = Field(j, "walls", line);
  if (!walls.is_array()) Fail(line, "walls must be an array of [x, y] pairs");
  for (size_t k = 0; k < walls.size(); ++k) {
    const Json& w = walls[k];
    if (!w.is_array() || w.size() != 2 || !w[0].is_number_integer() || !w[1].is_number_integer()) {
      Fail(line, fmt::format("walls[{}] = {} must be a pair of integers [x, y]", k, w.dump()));
    }
    const int64_t x = w[0].get<int64_t>(), y = w[1].get<int64_t>();
    if (const std::string why = InnerWallError(config.size, x, y); !why.empty()) {
      Fail(line, fmt::format("walls[{}] = {}", k, why));
    }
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
  const int obstacles =
      trace.task && FamilyOf(*trace.task) == Family::kDynamicObstacles ? Spec(*trace.task).params.count : 0;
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
    s.carries_box = false;
    s.carrying_contains.reset();
    if (trace.task) {
      const uint8_t held = batch.carrying[0];
      if (held != kCellEmpty) s.carrying = kCellTable[held].triple;
      if (IsBoxCell(held)) {
        s.carries_box = true;
        if (BoxContent(held) != kCellEmpty) s.carrying_contains = kCellTable[BoxContent(held)].triple;
      }
      s.obstacles.assign(batch.State(0).obstacles.begin(), batch.State(0).obstacles.begin() + obstacles);
    }
    return s;
  };
  on_step(snap(0.0, false, false));
  // Dynamic-Obstacles: the recorded positions after each step stand in for the env's draws (FORMAT_SUITE.md).
  std::array<std::array<uint8_t, 2>, kMaxObstacles> forced{};
  for (size_t k = 0; k < trace.actions.size(); ++k) {
    const bool recorded = obstacles > 0 && k + 1 < trace.steps.size() &&
                          static_cast<int>(trace.steps[k + 1].obstacles.size()) == obstacles;
    if (recorded) std::copy(trace.steps[k + 1].obstacles.begin(), trace.steps[k + 1].obstacles.end(), forced.begin());
    const Transition t = trace.task ? StepCellEnv(batch, 0, trace.actions[k], recorded ? &forced : nullptr)
                                    : StepEnv(batch, 0, trace.actions[k]);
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
    support::OwnedJson<Json> owned;  // the header holds the actions: freed without allocating (json_dom.h)
    Json& j = owned.value;
    support::ParseInto(j, trace.header_json.begin(), trace.header_json.end(), kMaxNesting);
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
  if (!trace.seeds_json.empty()) {
    support::OwnedJson<Json> seeds;
    support::ParseInto(seeds.value, trace.seeds_json.begin(), trace.seeds_json.end(), kMaxNesting);
    tail_ += ",\"seeds\":" + seeds.value.dump();
  }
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
