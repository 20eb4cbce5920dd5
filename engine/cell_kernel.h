// Cell kernel: the one step and obs encoder of every Minigrid task. (GridBatch cell plane, carrying, TaskState,
// agent pose, actions[N]) -> StepCellRange over one block -> StepOutputs slices, exactly the task's env.step +
// gen_obs.
//
// Design: two kernels, not one. RobotToExit keeps its own fast path (wall bitmasks, table-driven column copies in
// step.cc / obs_encoder_impl.h), untouched, so its speed and bits stay what they were. All Minigrid tasks share
// this kernel over a byte-per-cell plane: every object rule is a table load on the cell code (cell.h), and the
// families differ in their layout generator, a few numbers (grid, max_steps, see_through_walls) and, for the
// families whose env class overrides step(), a Rules type (engine/tasks/rules/rules.h). The block's step loop is
// instantiated per Rules type and view size, so the family is chosen once per block, never per env.
#pragma once
#include <array>
#include <cstdint>

#include "engine/grid_batch.h"
#include "engine/step.h"
#include "engine/task_state.h"

namespace gridppo::engine {

// One env, no auto-reset (replay and tests). forced_obstacles: a replay's recorded Dynamic-Obstacles positions
// after this step, in place of the env's own draws (nullptr: draw them).
Transition StepCellEnv(GridBatch& batch, int env, uint8_t action,
                       const std::array<std::array<uint8_t, 2>, kMaxObstacles>* forced_obstacles = nullptr);
// Envs [begin, end) with auto-reset, same contract as StepRange.
void StepCellRange(GridBatch& batch, int begin, int end, const uint8_t* actions, const StepOutputs& out);
// Writes env's current obs (the image, then the mission ints where config.mission_obs is set).
void EncodeCellObs(const GridBatch& batch, int env, uint8_t* out);

}  // namespace gridppo::engine
