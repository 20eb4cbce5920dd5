// Memory (envs/memory.py: MemoryEnv._gen_grid), in its draw order: hallway_end = _rand_int(4, size - 2) for the
// random_length ids (TaskParams.random_start), else size - 3; the start room's walls (rows h/2 - 2 and h/2 + 2 over
// x = 1..4, and (4, h/2 -+ 1)), the hallway's (rows h/2 -+ 1 over x = 5..hallway_end - 1), the columns hallway_end
// (open at h/2) and hallway_end + 2; the agent at (_rand_int(1, hallway_end + 1), h/2) facing right; a green key or
// ball at (1, h/2 - 1); then the end pair, [ball, key] or [key, ball], at (hallway_end + 1, h/2 - 2) and
// (hallway_end + 1, h/2 + 2). The success cell is the one next to the end object of the start object's type:
// TaskState.target = success_pos, other = failure_pos. The cells right of hallway_end + 2 stay empty.
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateMemory(const TaskSpec& spec, Draws& d) {
  const int w = spec.width, h = spec.height, mid = h / 2;
  TaskLayout l = BorderedTaskLayout(w, h);
  const int upper = mid - 2, lower = mid + 2;
  const int hallway_end = spec.params.random_start ? d.Int(4, w - 2) : w - 3;
  HorzWall(l, 1, upper, 4);
  HorzWall(l, 1, lower, 4);
  l.Set(4, upper + 1, kCellWall);
  l.Set(4, lower - 1, kCellWall);
  if (hallway_end > 5) {
    HorzWall(l, 5, upper + 1, hallway_end - 5);
    HorzWall(l, 5, lower - 1, hallway_end - 5);
  }
  VertWall(l, hallway_end, 0, h);
  l.Set(hallway_end, mid, kCellEmpty);
  VertWall(l, hallway_end + 2, 0, h);
  l.agent_x = d.Int(1, hallway_end + 1);
  l.agent_y = mid;
  l.agent_dir = 0;
  const bool start_key = d.Int(0, 2) == 0;  // _rand_elem([Key, Ball])
  l.Set(1, mid - 1, start_key ? KeyCell(kColorGreen) : BallCell(kColorGreen));
  const bool top_key = d.Int(0, 2) == 1;  // _rand_elem([[Ball, Key], [Key, Ball]]): the first's top object
  l.Set(hallway_end + 1, mid - 2, top_key ? KeyCell(kColorGreen) : BallCell(kColorGreen));
  l.Set(hallway_end + 1, mid + 2, top_key ? BallCell(kColorGreen) : KeyCell(kColorGreen));
  const int top_y = mid - 1, bottom_y = mid + 1;  // pos0 + (0, 1) and pos1 - (0, 1)
  const bool success_top = start_key == top_key;
  l.state.target_x = l.state.other_x = static_cast<uint8_t>(hallway_end + 1);
  l.state.target_y = static_cast<uint8_t>(success_top ? top_y : bottom_y);
  l.state.other_y = static_cast<uint8_t>(success_top ? bottom_y : top_y);
  return l;
}

}  // namespace gridppo::engine
