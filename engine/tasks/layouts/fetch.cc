// Fetch (envs/fetch.py: FetchEnv._gen_grid), in its draw order: numObjs objects, each a key or a ball of a uniform
// colour (repeats allowed) on a uniform empty cell (the agent is not placed yet, so every empty cell counts); then
// the agent anywhere empty with a uniform direction; then the target, one of the objects by index (a duplicate's
// index makes the same mission); then the phrasing _rand_int(0, 5). TaskState.mission = [type, colour, phrasing, 0].
#include <cassert>
#include <optional>

#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateFetch(const TaskSpec& spec, Draws& d) {
  const int n = spec.params.count;
  assert(n >= 1 && n <= 8);
  TaskLayout l = BorderedTaskLayout(spec.width, spec.height);
  l.agent_x = l.agent_y = -1;  // reset's agent_pos while _gen_grid places the objects
  uint8_t types[8], colors[8];
  for (int i = 0; i < n; ++i) {
    types[i] = d.Int(0, 2) == 0 ? kObjKey : kObjBall;  // _rand_elem(["key", "ball"])
    colors[i] = static_cast<uint8_t>(RandColor(d));
    [[maybe_unused]] const std::optional<Cell> c =
        PlaceObj(l, d, PickableCell(types[i], colors[i]), WholeGrid(l));
    assert(c);  // at most 3 objects in at least 9 inner cells
  }
  PlaceAgent(l, d, WholeGrid(l));
  const int target = d.Int(0, n);
  const int phrasing = d.Int(0, 5);
  l.state.mission = {types[target], colors[target], static_cast<uint8_t>(phrasing), 0};
  return l;
}

}  // namespace gridppo::engine
