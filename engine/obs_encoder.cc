// Obs encoder entry points: view-size dispatch for the fast encoder, and the per-cell reference encoder.
#include "engine/obs_encoder.h"

#include <cassert>
#include <cstring>
#include <type_traits>

#include "engine/cell_kernel.h"
#include "engine/obs_encoder_impl.h"

namespace gridppo::engine {

void EncodeObs(const GridBatch& batch, int env, uint8_t* out) {
  if (batch.config.IsCellTask()) {
    EncodeCellObs(batch, env, out);
    return;
  }
  detail::DispatchViewSize(batch.config.view_size,
                           [&](auto v) { detail::EncodeObsFixed<decltype(v)::value>(batch, env, out); });
}

void EncodeObsReference(const GridBatch& b, int env, uint8_t* out) {
  const int v = b.config.view_size, h = v / 2, n = b.config.size;
  const int ax = b.agent_x[env], ay = b.agent_y[env], dir = b.agent_dir[env];
  const int dx = detail::kDirDx[dir], dy = detail::kDirDy[dir], rx = -dy, ry = dx;
  // kind: 0 empty, 1 wall, 2 goal
  int kind[EnvConfig::kMaxViewSize][EnvConfig::kMaxViewSize];
  for (int i = 0; i < v; ++i) {
    for (int j = 0; j < v; ++j) {
      const int f = v - 1 - j, r = i - h;
      const int wx = ax + f * dx + r * rx, wy = ay + f * dy + r * ry;
      if (wx < 0 || wy < 0 || wx >= n || wy >= n || b.IsWall(env, wx, wy)) {
        kind[i][j] = 1;
      } else {
        kind[i][j] = (wx == n - 2 && wy == n - 2) ? 2 : 0;
      }
    }
  }
  bool mask[EnvConfig::kMaxViewSize][EnvConfig::kMaxViewSize] = {};
  if (b.config.see_through_walls) {
    for (int i = 0; i < v; ++i)
      for (int j = 0; j < v; ++j) mask[i][j] = true;
  } else {  // Grid.process_vis, sweep by sweep
    mask[h][v - 1] = true;
    for (int j = v - 1; j >= 0; --j) {
      for (int i = 0; i < v - 1; ++i) {
        if (!mask[i][j] || kind[i][j] == 1) continue;
        mask[i + 1][j] = true;
        if (j > 0) mask[i + 1][j - 1] = mask[i][j - 1] = true;
      }
      for (int i = v - 1; i > 0; --i) {
        if (!mask[i][j] || kind[i][j] == 1) continue;
        mask[i - 1][j] = true;
        if (j > 0) mask[i - 1][j - 1] = mask[i][j - 1] = true;
      }
    }
  }
  for (int i = 0; i < v; ++i) {
    for (int j = 0; j < v; ++j) {
      uint8_t* cell = out + (i * v + j) * 3;
      const uint8_t* src = kind[i][j] == 1 ? kWallCell : kind[i][j] == 2 ? kGoalCell : kEmptyCell;
      if (mask[i][j]) {
        std::memcpy(cell, src, 3);
      } else {
        std::memset(cell, 0, 3);
      }
    }
  }
  std::memcpy(out + (h * v + v - 1) * 3, kEmptyCell, 3);
}

}  // namespace gridppo::engine
