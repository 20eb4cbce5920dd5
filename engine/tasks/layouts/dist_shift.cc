// DistShift (envs/distshift.py: DistShiftEnv._gen_grid): nothing random. The goal at (w-2, 1), two lava strips over
// x = 3..w-4, one in row 1 and one in row strip2_row (2 for DistShift1, 5 for DistShift2), the agent at (1, 1)
// facing right.
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateDistShift(const TaskSpec& spec, Draws&) {
  const int w = spec.width, h = spec.height;
  TaskLayout l = BorderedTaskLayout(w, h);
  l.Set(w - 2, 1, kCellGoal);
  for (int i = 0; i < w - 6; ++i) {
    l.Set(3 + i, 1, kCellLava);
    l.Set(3 + i, spec.params.strip2_row, kCellLava);
  }
  return l;
}

}  // namespace gridppo::engine
