// Crossing (envs/crossing.py: CrossingEnv._gen_grid): LavaCrossing (lava rivers) and SimpleCrossing (wall rivers).
// The candidate rivers are the vertical lines x = 2, 4, .., h-3 and the horizontal lines y = 2, 4, .., w-3, in that
// order; np_random.shuffle then keeping the first num_crossings is a uniformly drawn ordered subset (RandSubset).
// Each chosen river is a full line of obstacles across the inner grid. The path through them is a shuffle of one
// "horizontal step" per vertical river and one "vertical step" per horizontal river: a uniform arrangement of the
// two kinds, drawn here one step at a time (no draw once only one kind is left, so one crossing draws nothing,
// as the shuffle of a single step decides nothing). Each step opens one uniformly drawn cell of the next river
// between the limits of the current room.
#include <algorithm>

#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateCrossing(const TaskSpec& spec, Draws& d) {
  const int w = spec.width, h = spec.height, n = spec.params.count;
  const uint8_t obstacle = spec.params.lava ? kCellLava : kCellWall;
  TaskLayout l = BorderedTaskLayout(w, h);
  l.Set(w - 2, h - 2, kCellGoal);
  // Candidates: index k < nv is vertical at x = 2 + 2k, else horizontal at y = 2 + 2 (k - nv).
  const int nv = (h - 3) / 2, nh = (w - 3) / 2;
  int chosen[16];
  RandSubset(d, nv + nh, n, chosen);
  int rivers_v[16], rivers_h[16], cv = 0, ch = 0;  // as long as `chosen`, which bounds them for the compiler too
  for (int i = 0; i < n; ++i) {
    if (chosen[i] < nv) rivers_v[cv++] = 2 + 2 * chosen[i];
    else rivers_h[ch++] = 2 + 2 * (chosen[i] - nv);
  }
  std::sort(rivers_v, rivers_v + cv);
  std::sort(rivers_h, rivers_h + ch);
  for (int k = 0; k < ch; ++k) HorzWall(l, 1, rivers_h[k], w - 2, obstacle);
  for (int k = 0; k < cv; ++k) VertWall(l, rivers_v[k], 1, h - 2, obstacle);
  // limits_v = [0] + rivers_v + [h-1] (x limits), limits_h = [0] + rivers_h + [w-1] (y limits).
  int limits_v[18], limits_h[18];
  limits_v[0] = limits_h[0] = 0;
  std::copy(rivers_v, rivers_v + cv, limits_v + 1);
  std::copy(rivers_h, rivers_h + ch, limits_h + 1);
  limits_v[cv + 1] = h - 1;
  limits_h[ch + 1] = w - 1;
  int room_i = 0, room_j = 0, steps_h = cv, steps_v = ch;  // a vertical river is crossed by a horizontal step
  while (steps_h + steps_v > 0) {
    const bool horizontal = steps_v == 0 || (steps_h > 0 && d.Int(0, steps_h + steps_v) < steps_h);
    int i, j;
    if (horizontal) {
      i = limits_v[room_i + 1];
      j = d.Int(limits_h[room_j] + 1, limits_h[room_j + 1]);
      ++room_i;
      --steps_h;
    } else {
      i = d.Int(limits_v[room_i] + 1, limits_v[room_i + 1]);
      j = limits_h[room_j + 1];
      ++room_j;
      --steps_v;
    }
    l.Set(i, j, kCellEmpty);
  }
  return l;
}

}  // namespace gridppo::engine
