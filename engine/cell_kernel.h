// Cell kernel: the one generic step and obs encoder of every Minigrid task. (GridBatch cell plane, carrying, agent
// pose, actions[N]) -> StepCellRange over one block -> StepOutputs slices, exactly MiniGridEnv.step + gen_obs.
//
// Design: two kernels, not one. RobotToExit keeps its own fast path (wall bitmasks, table-driven column copies in
// step.cc / obs_encoder_impl.h), untouched, so its speed and bits stay what they were. All Minigrid tasks share
// this one generic kernel over a byte-per-cell plane: the tasks differ only in their layout generator and in
// three numbers (size, max_steps, see_through_walls), and every object rule is a table load on the cell code
// (cell.h), so a kernel per task would duplicate code for no gain. StepRange picks the kernel once per block.
#pragma once
#include <cstdint>

#include "engine/grid_batch.h"
#include "engine/step.h"

namespace gridppo::engine {

// One env, no auto-reset (replay and tests).
Transition StepCellEnv(GridBatch& batch, int env, uint8_t action);
// Envs [begin, end) with auto-reset, same contract as StepRange.
void StepCellRange(GridBatch& batch, int begin, int end, const uint8_t* actions, const StepOutputs& out);
// Writes env's current obs (view * view * 3 bytes).
void EncodeCellObs(const GridBatch& batch, int env, uint8_t* out);

}  // namespace gridppo::engine
