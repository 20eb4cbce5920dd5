// Minigrid task generators: Philox4x64(key = seed, counter = {kRngTaskLayout, env, episode, block}) -> 32-bit words
// -> exact uniform integers (Lemire's multiply with rejection) -> each task's _gen_grid rules.
#include "engine/task_layout.h"

#include <Random123/philox.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>

#include "engine/rng_domains.h"

namespace gridppo::engine {
namespace {

// Sequential uniform draws from one episode's counter stream.
class Draws {
 public:
  Draws(uint64_t seed, uint64_t env, uint64_t episode) : key_{{seed, 0}}, env_(env), episode_(episode) {}

  // Uniform in [lo, hi), like np_random.integers(lo, hi) / _rand_int(lo, hi). Unbiased: rejection on the low word.
  int Int(int lo, int hi) {
    assert(hi > lo);
    const uint32_t n = static_cast<uint32_t>(hi - lo);
    uint64_t m = uint64_t{Next()} * n;
    if (static_cast<uint32_t>(m) < n) {
      const uint32_t threshold = (0u - n) % n;
      while (static_cast<uint32_t>(m) < threshold) m = uint64_t{Next()} * n;
    }
    return lo + static_cast<int>(m >> 32);
  }

 private:
  uint32_t Next() {
    if (used_ == 8) {
      words_ = rng_({{kRngTaskLayout, env_, episode_, block_++}}, key_);
      used_ = 0;
    }
    const uint32_t u = static_cast<uint32_t>(words_[used_ >> 1] >> ((used_ & 1) * 32));
    ++used_;
    return u;
  }

  r123::Philox4x64 rng_;
  r123::Philox4x64::key_type key_;
  uint64_t env_, episode_, block_ = 0;
  r123::Philox4x64::ctr_type words_{};
  int used_ = 8;
};

// place_obj / place_agent: a uniformly chosen empty cell of [x0, x1) x [y0, y1) that is not (skip_x, skip_y).
struct Cell {
  int x, y;
};
Cell PlaceUniform(const TaskLayout& l, Draws& d, int x0, int y0, int x1, int y1, int skip_x = -1, int skip_y = -1) {
  // The eligible cells in the order of Minigrid's scan (x outer, y inner), kept as one bit mask per column, bit y:
  // the masks are built a row at a time (contiguous bytes, which the compiler vectorizes), the pick is the k-th set
  // bit. Listing the cells one by one was a tenth of a FourRooms step.
  static_assert(kPlaneSide <= 32);
  std::array<uint32_t, kPlaneSide> columns{};
  for (int y = y0; y < y1; ++y) {
    const uint8_t* row = l.cells.data() + y * kPlaneSide;
    for (int x = x0; x < x1; ++x) columns[x] |= static_cast<uint32_t>(row[x] == kCellEmpty) << y;
  }
  if (skip_x >= x0 && skip_x < x1 && skip_y >= y0 && skip_y < y1) columns[skip_x] &= ~(1u << skip_y);
  int n = 0;
  for (int x = x0; x < x1; ++x) n += std::popcount(columns[x]);
  assert(n > 0);
  int k = d.Int(0, n);
  for (int x = x0;; ++x) {
    uint32_t m = columns[x];
    const int count = std::popcount(m);
    if (k < count) {
      for (; k > 0; --k) m &= m - 1;
      return {x, std::countr_zero(m)};
    }
    k -= count;
  }
}

TaskLayout Empty8() {
  TaskLayout l = BorderedTaskLayout(8);
  l.Set(6, 6, kCellGoal);
  return l;
}

TaskLayout FourRooms(Draws& d) {
  TaskLayout l = BorderedTaskLayout(19);
  for (int k = 0; k < 19; ++k) {
    l.Set(9, k, kCellWall);
    l.Set(k, 9, kCellWall);
  }
  // The four gaps, in _gen_grid's draw order.
  l.Set(9, d.Int(1, 9), kCellEmpty);
  l.Set(d.Int(1, 9), 9, kCellEmpty);
  l.Set(d.Int(10, 18), 9, kCellEmpty);
  l.Set(9, d.Int(10, 18), kCellEmpty);
  const Cell a = PlaceUniform(l, d, 0, 0, 19, 19);
  l.agent_x = a.x;
  l.agent_y = a.y;
  l.agent_dir = d.Int(0, 4);
  const Cell g = PlaceUniform(l, d, 0, 0, 19, 19, a.x, a.y);
  l.Set(g.x, g.y, kCellGoal);
  return l;
}

// CrossingEnv with size 9 and one crossing: the shuffled river list's first entry is a uniform pick of the 6
// rivers (vertical at x = 2, 4, 6, then horizontal at y = 2, 4, 6); the one opening is uniform along it.
TaskLayout SimpleCrossingS9N1(Draws& d) {
  TaskLayout l = BorderedTaskLayout(9);
  l.Set(7, 7, kCellGoal);
  const int river = d.Int(0, 6);
  const bool vertical = river < 3;
  const int at = 2 + 2 * (river % 3);
  for (int k = 1; k <= 7; ++k) vertical ? l.Set(at, k, kCellWall) : l.Set(k, at, kCellWall);
  const int gap = d.Int(1, 8);
  vertical ? l.Set(at, gap, kCellEmpty) : l.Set(gap, at, kCellEmpty);
  return l;
}

TaskLayout LavaGapS7(Draws& d) {
  TaskLayout l = BorderedTaskLayout(7);
  l.Set(5, 5, kCellGoal);
  const int gx = d.Int(2, 5), gy = d.Int(1, 6);
  for (int y = 1; y <= 5; ++y) l.Set(gx, y, kCellLava);
  l.Set(gx, gy, kCellEmpty);
  return l;
}

TaskLayout DoorKey8(Draws& d) {
  TaskLayout l = BorderedTaskLayout(8);
  l.Set(6, 6, kCellGoal);
  const int split = d.Int(2, 6);
  for (int y = 0; y < 8; ++y) l.Set(split, y, kCellWall);
  const Cell a = PlaceUniform(l, d, 0, 0, split, 8);
  l.agent_x = a.x;
  l.agent_y = a.y;
  l.agent_dir = d.Int(0, 4);
  l.Set(split, d.Int(1, 6), DoorCell(kColorYellow, kDoorLocked));
  const Cell k = PlaceUniform(l, d, 0, 0, split, 8, a.x, a.y);
  l.Set(k.x, k.y, KeyCell(kColorYellow));
  return l;
}

}  // namespace

TaskLayout BorderedTaskLayout(int size) {
  assert(size >= 3 && size <= kPlaneSide);
  size = std::clamp(size, 3, kPlaneSide);  // states the bound for the optimiser too (asserts are off in Release)
  TaskLayout l;
  l.size = size;
  for (int i = 0; i < size; ++i) {
    l.Set(i, 0, kCellWall);
    l.Set(i, size - 1, kCellWall);
    l.Set(0, i, kCellWall);
    l.Set(size - 1, i, kCellWall);
  }
  return l;
}

TaskLayout GenerateTaskLayout(Task task, uint64_t seed, uint64_t env_index, uint64_t episode_index) {
  Draws d(seed, env_index, episode_index);
  switch (task) {
    case Task::kEmpty8: return Empty8();
    case Task::kFourRooms: return FourRooms(d);
    case Task::kSimpleCrossingS9N1: return SimpleCrossingS9N1(d);
    case Task::kLavaGapS7: return LavaGapS7(d);
    case Task::kDoorKey8: return DoorKey8(d);
    case Task::kRobotToExit: break;
  }
  assert(false && "RobotToExit has no cell layout");
  return BorderedTaskLayout(kPlaneSide);
}

}  // namespace gridppo::engine
