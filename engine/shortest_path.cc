// BFS over the 4 * size^2 agent states; edges are the three actions that can change the state.
#include "engine/shortest_path.h"

#include <array>
#include <cstdint>

namespace gridppo::engine {

std::optional<int> ShortestPath(const Layout& layout) {
  constexpr int kDx[4] = {1, 0, -1, 0};
  constexpr int kDy[4] = {0, 1, 0, -1};
  const int n = layout.size;
  const int gx = n - 2, gy = n - 2;
  constexpr int kMaxStates = Layout::kMaxCells * 4;
  std::array<int16_t, kMaxStates> dist;
  dist.fill(-1);
  std::array<int16_t, kMaxStates> queue;
  auto id = [n](int x, int y, int d) { return (y * n + x) * 4 + d; };
  int head = 0, tail = 0;
  const int start = id(1, 1, 0);
  dist[start] = 0;
  queue[tail++] = static_cast<int16_t>(start);
  while (head < tail) {
    const int s = queue[head++];
    const int d = s & 3, cell = s >> 2, x = cell % n, y = cell / n;
    const int next_dist = dist[s] + 1;
    const int fx = x + kDx[d], fy = y + kDy[d];
    if (!layout.IsWall(fx, fy)) {
      if (fx == gx && fy == gy) return next_dist;
      const int t = id(fx, fy, d);
      if (dist[t] < 0) {
        dist[t] = static_cast<int16_t>(next_dist);
        queue[tail++] = static_cast<int16_t>(t);
      }
    }
    for (int nd : {(d + 3) & 3, (d + 1) & 3}) {
      const int t = id(x, y, nd);
      if (dist[t] < 0) {
        dist[t] = static_cast<int16_t>(next_dist);
        queue[tail++] = static_cast<int16_t>(t);
      }
    }
  }
  return std::nullopt;
}

}  // namespace gridppo::engine
