// A BatchedEnv's state after it was restored from outside (a checkpoint's env.* columns) -> FindStateError -> the
// first value outside its domain, or nothing. Every column the step kernels, the obs encoder and the layout draws
// index with is checked, so a state that passes can be stepped without reading out of bounds:
//   RobotToExit  walls: every padded mask bit outside the grid and on the border ring set, row and column masks
//                describing the same walls, the start (1, 1) and the goal free;
//   tasks        cells: valid codes of the task (Empty/FourRooms/SimpleCrossing: empty, wall, goal; LavaGap: + lava;
//                DoorKey: + the yellow key and door), walls on the border ring, the plane beyond the task's grid empty (as every layout leaves it);
//                carrying: nothing, or a key the task has;
//   both         agent_x/agent_y inside the border on a cell the agent may stand on (not a wall, key or closed
//                door), agent_dir in 0..3, step_count = episode_length in 0..max_steps, episode_return finite in
//                [0, 1] (the one goal reward), and obs equal to the encoding of that state.
// The trace parser (engine/trace.h) holds its input to the same domains.
// Threading: reads only; any thread that may read the env.
#pragma once

#include <string>

#include "engine/batched_env.h"

namespace gridppo::engine {

// "" when every column is in its domain, else "<column>[<env>] = <value> <why>", e.g.
// "agent_dir[1] = 255 is outside 0..3" or "walls[0] has no wall at border cell (0, 4)".
std::string FindStateError(const BatchedEnv& env);

}  // namespace gridppo::engine
