// `gridppo tasks`: the task registry (engine/task.h) -> one row per id (family, grid, step limit, occlusion, object
// types, what its mission ints carry) as a table, or with --json one JSON array.
#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/mission.h"
#include "engine/task.h"
#include "tools/commands.h"

namespace gridppo::tools {
namespace {

std::vector<std::string> ObjectNames(engine::Task task) {
  std::vector<std::string> names;
  for (int t = 0; t < 11; ++t) {
    if (engine::TaskObjectTypes(task) >> t & 1) names.emplace_back(engine::ObjectName(t));
  }
  return names;
}

void PrintTasks(bool json) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  if (!json) {
    fmt::print("{:<42} {:<19} {:>7} {:>9} {:>7} {:>5}  {:<22} {}\n", "id", "family", "grid", "max_steps", "actions",
               "see", "objects", "mission");
  }
  for (int i = 0; i < engine::kNumTasks; ++i) {
    const auto task = static_cast<engine::Task>(i);
    const engine::TaskSpec& s = engine::Spec(task);
    const std::vector<std::string> objects = ObjectNames(task);
    // RobotToExit's grid and step limit come from env.size (default 10: 4 * 10^2 steps).
    const std::string grid = s.width ? fmt::format("{}x{}", s.width, s.height) : "size";
    const std::string steps = s.max_steps ? std::to_string(s.max_steps) : "4*size^2";
    if (json) {
      rows.push_back({{"id", s.name},
                      {"family", engine::FamilyName(s.family)},
                      {"width", s.width},
                      {"height", s.height},
                      {"max_steps", s.max_steps},
                      {"actions", engine::TaskActionCount(task)},
                      {"see_through_walls", s.see_through_walls},
                      {"objects", objects},
                      {"mission", engine::MissionKind(s.family)}});
    } else {
      fmt::print("{:<42} {:<19} {:>7} {:>9} {:>7} {:>5}  {:<22} {}\n", s.name, engine::FamilyName(s.family), grid,
                 steps, engine::TaskActionCount(task), s.see_through_walls ? "yes" : "no", fmt::format("{}", fmt::join(objects, ",")),
                 engine::MissionKind(s.family));
    }
  }
  if (json) fmt::print("{}\n", rows.dump());
}

}  // namespace

void RegisterTasks(CLI::App& app) {
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("tasks", "List every task id: family, grid, step limit, occlusion, objects, mission");
  cmd->add_flag("--json", *json, "One JSON array instead of the table");
  cmd->footer("A task id is a value of env.task (train --set env.task=ID, bench env --task ID, render --task ID,\n"
              "gridppo.VectorEnv(n, task=ID)).");
  cmd->callback([json] { PrintTasks(*json); });
}

}  // namespace gridppo::tools
