// Dynamic-Obstacles' rules (envs/dynamicobstacles.py: DynamicObstaclesEnv.step). Before MiniGridEnv.step:
//   - the action space is Discrete(3): any action >= 3 becomes left;
//   - not_clear = the front cell holds anything but the goal, read before the balls move;
//   - each ball in env.obstacles order (TaskState.obstacles) tries place_obj(top = cur_pos - (1, 1), size = (3, 3),
//     max_tries = 100): 101 uniform tries over the 3x3 square, each refused on a non-empty cell or the agent's;
//     where all fail (RecursionError) the ball stays. So with k of the n cells eligible, a ball stays with
//     probability (1 - k/n)^101 and otherwise moves to a uniform eligible cell; later balls see earlier moves.
// After it: forward with not_clear ends the episode with reward -1 (also when the ball has moved away and the
// agent stepped forward, and also into a wall). A replay takes the recorded positions instead of drawing them.
// Draws: Philox4x64(key = seed, counter = {kRngObstacleMoves, env, episode, step << 8 | draw}): ball i takes 64-bit
// word i (draws 0 and 1; low half: stay or not, high half: which cell); the rare rejections of a uniform pick take
// words from draw 2 on, in ball order.
//
// Speed: the balls move one after another, and each sees the cells the earlier ones left and took; done that way
// the step is one long dependency chain. Instead every ball's eligible cells are first read from the cells as they
// are before any ball moves (independent work the core runs side by side), then the balls move
// in order, and a ball whose 3x3 square an earlier move touched reads its eligible cells again. Each ball then
// draws its choice at its turn, so the moves (and the rejection words' order) are exactly the sequential rule's.
#pragma once
#include <Random123/philox.h>

#include <array>
#include <bit>
#include <cstdint>
#if defined(__BMI2__) || defined(__SSE2__)
#include <immintrin.h>
#endif

#include "engine/rng_domains.h"
#include "engine/tasks/rules/rules.h"

namespace gridppo::engine {

namespace detail {

// stay[n][k] = floor((1 - k/n)^101 * 2^32): a ball whose square has n cells, k of them eligible, stays when the
// low half of its word is below this.
struct StayThresholds {
  uint32_t stay[10][10];
};
constexpr StayThresholds MakeStayThresholds() {
  StayThresholds t{};
  for (int n = 1; n <= 9; ++n) {
    for (int k = 0; k <= n; ++k) {
      double p = 1.0;
      for (int i = 0; i < 101; ++i) p *= static_cast<double>(n - k) / n;
      const double scaled = p * 4294967296.0;
      t.stay[n][k] = scaled >= 4294967295.0 ? 0xFFFFFFFFu : static_cast<uint32_t>(scaled);
    }
  }
  return t;
}
inline constexpr StayThresholds kStayThresholds = MakeStayThresholds();

// The step's words: ball i's word, and further words for the rejections.
class ObstacleWords {
 public:
  explicit ObstacleWords(const CellEnv& e) : key_{{e.seed, 0}}, env_(e.env_index), episode_(e.episode), step_(e.step) {}
  // Words 0..7 (one per ball), from draws 0 and 1.
  void Balls(uint64_t (&w)[kMaxObstacles], int n) {
    const auto a = rng_({{kRngObstacleMoves, env_, episode_, Counter(0)}}, key_);
    for (int i = 0; i < 4; ++i) w[i] = a[i];
    if (n > 4) {
      const auto b = rng_({{kRngObstacleMoves, env_, episode_, Counter(1)}}, key_);
      for (int i = 0; i < 4; ++i) w[4 + i] = b[i];
    }
  }
  // The next rejection word, from draw 2 on.
  uint64_t Extra() {
    if (used_ == 4) {
      words_ = rng_({{kRngObstacleMoves, env_, episode_, Counter(draw_++)}}, key_);
      used_ = 0;
    }
    return words_[used_++];
  }

 private:
  uint64_t Counter(uint64_t draw) const { return static_cast<uint64_t>(step_) << 8 | draw; }
  r123::Philox4x64 rng_;
  r123::Philox4x64::key_type key_;
  uint64_t env_, episode_;
  int step_;
  uint64_t draw_ = 2;
  r123::Philox4x64::ctr_type words_{};
  int used_ = 4;
};

}  // namespace detail

struct DynamicObstaclesRules {
  static constexpr bool kTracksTarget = false;
  struct Before {
    bool not_clear;
  };

  static uint8_t BeforeStep(const CellEnv& e, uint8_t action, Before& before) {
    if (action >= 3) action = kLeft;
    const int fx = e.FrontX(), fy = e.FrontY();
    const uint8_t front = e.Inside(fx, fy) ? e.Cell(fx, fy) : kCellWall;
    before.not_clear = front != kCellEmpty && front != kCellGoal;
    MoveObstacles(e);
    return action;
  }

  static void AfterStep(const CellEnv&, uint8_t action, const Before& before, Transition& t) {
    if (action == kForward && before.not_clear) {
      t.reward = -1.0;
      t.terminated = true;
    }
  }

  static void MoveObstacles(const CellEnv& e) {
    const int count = e.num_obstacles;
    // Locals: the plane's stores below may alias anything a CellEnv points at.
    uint8_t* const plane = e.plane;
    const int stride = e.stride, width = e.width, height = e.height;
    if (e.forced_obstacles) {
      for (int i = 0; i < count; ++i) {
        auto& pos = e.state->obstacles[i];
        Move(plane, stride, pos, (*e.forced_obstacles)[i][0], (*e.forced_obstacles)[i][1]);
      }
      return;
    }
    // The grid's empty cells as row masks (bit x of free[y]), the agent's cell taken out, kept up to date as the
    // balls move; `touched` marks the cells a move changed.
    uint32_t free[kMaxRows], touched[kMaxRows] = {};
    for (int y = 0; y < height; ++y) free[y] = EmptyRow(plane + y * stride, width, stride);
    free[*e.y] &= ~(1u << *e.x);
    detail::ObstacleWords draws(e);
    uint64_t words[kMaxObstacles];
    draws.Balls(words, count);
    // Every ball's square and eligible cells as the cells are before any move.
    Square squares[kMaxObstacles];
    uint32_t eligible[kMaxObstacles];
    for (int i = 0; i < count; ++i) {
      squares[i] = SquareOf(e.state->obstacles[i], width, height);
      eligible[i] = squares[i].Rows(free);
    }
    for (int i = 0; i < count; ++i) {
      const Square& q = squares[i];
      // An earlier move changed its square: its eligible cells again, from the cells as they are now.
      if (q.Rows(touched)) eligible[i] = q.Rows(free);
      const uint32_t chosen = Choose(q, eligible[i], words[i], draws);
      if (chosen == 0) continue;
      const int bit = std::countr_zero(chosen);
      const int nx = q.x0 + (bit & 3), ny = q.y0 + (bit >> 2);
      auto& pos = e.state->obstacles[i];
      const int ox = pos[0], oy = pos[1];
      Move(plane, stride, pos, nx, ny);
      free[ny] &= ~(1u << nx);
      free[oy] |= 1u << ox;  // a ball never stands on the agent's cell, so its old cell is free for later balls
      touched[ny] |= 1u << nx;
      touched[oy] |= 1u << ox;
    }
  }

  // A ball's 3x3 square (place_obj's rectangle: top clipped at 0, the far side at the grid's edge; a ball inside
  // the border always has its whole square).
  struct Square {
    int x0, y0, w, h;
    // Its cells of row masks m, as bits (y - y0) * 4 + (x - x0).
    uint32_t Rows(const uint32_t* m) const {
      if (w == 3 && h == 3) return (m[y0] >> x0 & 7u) | (m[y0 + 1] >> x0 & 7u) << 4 | (m[y0 + 2] >> x0 & 7u) << 8;
      const uint32_t cols = (1u << w) - 1;
      uint32_t bits = 0;
      for (int r = 0; r < h; ++r) bits |= (m[y0 + r] >> x0 & cols) << (4 * r);
      return bits;
    }
  };
  static Square SquareOf(const std::array<uint8_t, 2>& pos, int width, int height) {
    const int x0 = pos[0] > 0 ? pos[0] - 1 : 0, y0 = pos[1] > 0 ? pos[1] - 1 : 0;
    return {x0, y0, (x0 + 3 < width ? x0 + 3 : width) - x0, (y0 + 3 < height ? y0 + 3 : height) - y0};
  }

  // The ball's choice among its eligible cells with word w: 0 to stay, else the chosen cell's bit.
  static uint32_t Choose(const Square& q, uint32_t eligible, uint64_t w, detail::ObstacleWords& draws) {
    const int k = std::popcount(eligible);
    if (k == 0 || static_cast<uint32_t>(w) < detail::kStayThresholds.stay[q.w * q.h][k]) return 0;
    return NthSetBit(eligible, Uniform(draws, static_cast<uint32_t>(w >> 32), static_cast<uint32_t>(k)));
  }

  static void Move(uint8_t* plane, int stride, std::array<uint8_t, 2>& pos, int nx, int ny) {
    const int ox = pos[0], oy = pos[1];
    if (nx == ox && ny == oy) return;
    plane[ny * stride + nx] = plane[oy * stride + ox];
    plane[oy * stride + ox] = kCellEmpty;
    pos = {static_cast<uint8_t>(nx), static_cast<uint8_t>(ny)};
  }

  static constexpr int kMaxRows = 32;
  // The empty cells of one plane row of `width` cells, as bits x: one compare of the row's stride bytes where the
  // stride is 8 or 16 (every Dynamic-Obstacles grid's), a byte at a time otherwise.
  static uint32_t EmptyRow(const uint8_t* row, int width, int stride) {
    uint32_t m = 0;
#if defined(__SSE2__)
    if (stride == 16) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row));
      m = static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_setzero_si128())));
    } else if (stride == 8) {
      const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(row));
      m = static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_setzero_si128()))) & 0xFFu;
    } else
#endif
    {
      for (int x = 0; x < width; ++x) m |= static_cast<uint32_t>(row[x] == kCellEmpty) << x;
    }
    return m & ((1u << width) - 1);
  }

  // The lowest bit of m above its `n` lowest set bits.
  static uint32_t NthSetBit(uint32_t m, int n) {
#if defined(__BMI2__)
    return _pdep_u32(1u << n, m);
#else
    for (; n > 0; --n) m &= m - 1;
    return m & (0u - m);
#endif
  }

  // Uniform in [0, k) from the 32-bit word u, 1 <= k <= 9 (Lemire's multiply; the rare rejection, below a
  // threshold of at most 8 in 2^32, takes further words). The thresholds (2^32 - k) mod k are a table: a division
  // per ball was a tenth of the step.
  static int Uniform(detail::ObstacleWords& draws, uint32_t u, uint32_t k) {
    static constexpr uint32_t kThreshold[10] = {0, 0, 0, 1, 0, 1, 4, 4, 0, 4};
    uint64_t m = uint64_t{u} * k;
    while (static_cast<uint32_t>(m) < kThreshold[k]) m = (draws.Extra() >> 32) * k;
    return static_cast<int>(m >> 32);
  }
};

}  // namespace gridppo::engine
