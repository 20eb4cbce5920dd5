// TaskLayout: the initial state of one Minigrid-task episode (cell plane + agent start). (task, seed, env index,
// episode index) -> GenerateTaskLayout -> TaskLayout -> GridBatch's cell plane; traces build one from their grid.
//
// The generators follow each Minigrid _gen_grid rule for rule, drawing from the counter-based Philox stream instead
// of np_random: the same distribution over layouts, not the same draws. Rejection loops of place_obj are replaced
// by one uniform pick among the eligible cells, which has the same distribution and a bounded cost.
#pragma once
#include <array>
#include <cstdint>

#include "engine/cell.h"
#include "engine/task.h"

namespace gridppo::engine {

struct TaskLayout {
  int size = 0;                                // grid side, border included (<= kPlaneSide)
  std::array<uint8_t, kPlaneCells> cells{};    // cell code at (x, y) is cells[y * kPlaneSide + x]
  int agent_x = 1, agent_y = 1, agent_dir = 0;

  uint8_t At(int x, int y) const { return cells[y * kPlaneSide + x]; }
  void Set(int x, int y, uint8_t code) { cells[y * kPlaneSide + x] = code; }
  bool operator==(const TaskLayout&) const = default;
};

// Walls on the border ring of a size x size grid, everything else empty.
TaskLayout BorderedTaskLayout(int size);

// A Minigrid task's layout (task must not be RobotToExit). Pure: depends only on the arguments.
TaskLayout GenerateTaskLayout(Task task, uint64_t seed, uint64_t env_index, uint64_t episode_index);

}  // namespace gridppo::engine
