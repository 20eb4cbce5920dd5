// PutNear (envs/putnear.py: PutNearEnv._gen_grid), in its draw order: numObjs objects of distinct (type, colour)
// pairs (type key, ball or box, colour uniform; Minigrid redraws a pair it already has: each object is uniform over
// the unused pairs, DrawUnused), each on a uniform empty cell at Chebyshev distance >= 2 from every earlier object
// (near_obj; the agent is not placed yet); the agent anywhere empty with a uniform direction; the object to move,
// one of the objects; the target, uniform among the others (Minigrid redraws targetIdx == objIdx: one draw over the
// n - 1 other indices has the accepted draw's distribution). TaskState.target = target_pos, other = move_pos,
// mission = [move type, move colour, target type, target colour].
#include <cassert>
#include <cstdlib>

#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GeneratePutNear(const TaskSpec& spec, Draws& d) {
  const int n = spec.params.count;
  assert(n >= 2 && n <= 8);
  TaskLayout l = BorderedTaskLayout(spec.width, spec.height);
  l.agent_x = l.agent_y = -1;  // reset's agent_pos while _gen_grid places the objects
  LooseObject objects[8];
  const auto near_obj = [&objects](int i, int x, int y) {
    for (int j = 0; j < i; ++j) {
      if (std::abs(x - objects[j].pos.x) <= 1 && std::abs(y - objects[j].pos.y) <= 1) return true;
    }
    return false;
  };
  // Never short of cells: two objects' 3x3 squares cover at most 18 of the 8x8 grid's 36 inner cells, one at most
  // 9 of the 6x6 grid's 16.
  [[maybe_unused]] const bool placed = PlaceDistinctObjects(l, d, n, objects, near_obj);
  assert(placed);
  PlaceAgent(l, d, WholeGrid(l));
  const int move = d.Int(0, n);
  int target = d.Int(0, n - 1);
  target += target >= move;
  l.state.target_x = static_cast<uint8_t>(objects[target].pos.x);
  l.state.target_y = static_cast<uint8_t>(objects[target].pos.y);
  l.state.other_x = static_cast<uint8_t>(objects[move].pos.x);
  l.state.other_y = static_cast<uint8_t>(objects[move].pos.y);
  l.state.mission = {objects[move].type, objects[move].color, objects[target].type, objects[target].color};
  return l;
}

}  // namespace gridppo::engine
