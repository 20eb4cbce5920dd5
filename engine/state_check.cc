// FindStateError: the domain of each state column, env by env, cheapest checks first; obs last, since encoding
// needs every other column valid.
#include "engine/state_check.h"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "engine/cell.h"
#include "engine/obs_encoder.h"

namespace gridppo::engine {
namespace {

// The cell codes a task's episodes can hold (its generator's, plus what the agent's actions make of them).
bool CellAllowed(Task task, uint8_t code) {
  if (code == kCellEmpty || code == kCellWall || code == kCellGoal) return true;
  switch (task) {
    case Task::kLavaGapS7: return code == kCellLava;
    case Task::kDoorKey8:
      return code == KeyCell(kColorYellow) || code == DoorCell(kColorYellow, kDoorOpen) ||
             code == DoorCell(kColorYellow, kDoorClosed) || code == DoorCell(kColorYellow, kDoorLocked);
    default: return false;
  }
}

bool MaskBit(const uint64_t* masks, int index, int bit) { return (masks[index] >> bit) & 1; }

// RobotToExit's padded masks (grid_batch.h): row mask r covers world row r - half_view, bit x + bit_offset is (x, y).
std::string WallsError(const GridBatch& b, int e) {
  const uint64_t* rows = b.RowMasks(e);
  const uint64_t* cols = b.ColumnMasks(e);
  const int n = b.config.size;
  for (int m = 0; m < b.mask_count; ++m) {
    for (int bit = 0; bit < 64; ++bit) {
      const int world = m - b.half_view, along = bit - b.bit_offset;  // (along, world) for rows, (world, along) cols
      const bool inside = world >= 0 && world < n && along >= 0 && along < n;
      const bool border = inside && (world == 0 || world == n - 1 || along == 0 || along == n - 1);
      if (!inside || border) {
        if (!MaskBit(rows, m, bit)) return fmt::format("walls[{}] has no wall at border cell ({}, {})", e, along, world);
        if (!MaskBit(cols, m, bit)) return fmt::format("walls[{}] has no wall at border cell ({}, {})", e, world, along);
        continue;
      }
      // Inner cell (x, y) = (along, world) in the row masks; the column masks must agree.
      const int x = along, y = world;
      if (MaskBit(rows, m, bit) != MaskBit(cols, x + b.half_view, y + b.bit_offset)) {
        return fmt::format("walls[{}]: the row and column masks disagree at ({}, {})", e, x, y);
      }
    }
  }
  if (b.IsWall(e, 1, 1)) return fmt::format("walls[{}] has a wall on the start (1, 1)", e);
  if (b.IsWall(e, n - 2, n - 2)) return fmt::format("walls[{}] has a wall on the goal ({}, {})", e, n - 2, n - 2);
  return "";
}

std::string CellsError(const GridBatch& b, int e) {
  const uint8_t* plane = b.Plane(e);
  const int n = b.config.size;
  for (int y = 0; y < kPlaneSide; ++y) {
    for (int x = 0; x < kPlaneSide; ++x) {
      const uint8_t code = plane[y * kPlaneSide + x];
      const bool inner = x >= 1 && y >= 1 && x <= n - 2 && y <= n - 2;
      if (x >= n || y >= n) {  // the plane beyond the task's grid: empty in every layout
        if (code != kCellEmpty) {
          return fmt::format("cells[{}] = {} at ({}, {}) is outside the {}x{} grid, where every layout holds {}", e,
                             code, x, y, n, n, kCellEmpty);
        }
        continue;
      }
      if (!inner && code != kCellWall) {
        return fmt::format("cells[{}] = {} at ({}, {}) is not a wall, but the cell is on the border ring", e, code, x,
                           y);
      }
      if (inner && !CellAllowed(b.config.task, code)) {
        return fmt::format("cells[{}] = {} at ({}, {}) is not a cell of {}", e, code, x, y, TaskName(b.config.task));
      }
    }
  }
  const uint8_t carried = b.carrying[e];
  if (carried != kCellEmpty && !(IsKeyCell(carried) && CellAllowed(b.config.task, carried))) {
    return fmt::format("carrying[{}] = {} is not an object {} lets the agent carry", e, carried,
                       TaskName(b.config.task));
  }
  return "";
}

}  // namespace

std::string FindStateError(const BatchedEnv& env) {
  const GridBatch& b = env.batch();
  const int n = b.config.size;
  const bool cells = b.config.IsCellTask();
  for (int e = 0; e < b.num_envs; ++e) {
    if (std::string why = cells ? CellsError(b, e) : WallsError(b, e); !why.empty()) return why;
    const int x = b.agent_x[e], y = b.agent_y[e];
    if (x < 1 || x > n - 2) return fmt::format("agent_x[{}] = {} is outside 1..{}", e, x, n - 2);
    if (y < 1 || y > n - 2) return fmt::format("agent_y[{}] = {} is outside 1..{}", e, y, n - 2);
    const bool standable = cells ? kCellTable[b.Plane(e)[y * kPlaneSide + x]].overlap : !b.IsWall(e, x, y);
    if (!standable) return fmt::format("agent_x[{}], agent_y[{}] = ({}, {}) is a cell the agent cannot stand on", e, e, x, y);
    if (b.agent_dir[e] > 3) return fmt::format("agent_dir[{}] = {} is outside 0..3", e, b.agent_dir[e]);
    if (b.step_count[e] < 0 || b.step_count[e] > b.max_steps) {
      return fmt::format("step_count[{}] = {} is outside 0..{} (max_steps)", e, b.step_count[e], b.max_steps);
    }
    if (b.episode_length[e] != b.step_count[e]) {
      return fmt::format("episode_length[{}] = {} differs from step_count[{}] = {}", e, b.episode_length[e], e,
                         b.step_count[e]);
    }
    const double r = b.episode_return[e];
    if (!std::isfinite(r) || r < 0.0 || r > 1.0) return fmt::format("episode_return[{}] = {} is outside [0, 1]", e, r);
  }
  // Every column is in its domain, so the encoder reads in bounds; the obs must be what the state shows.
  std::vector<uint8_t> expect(static_cast<size_t>(env.obs_size()));
  for (int e = 0; e < b.num_envs; ++e) {
    EncodeObs(b, e, expect.data());
    const std::span<const uint8_t> obs = env.obs(e);
    for (int i = 0; i < env.obs_size(); ++i) {
      if (obs[i] != expect[i]) {
        return fmt::format("obs[{}] does not show the env's state (byte {} is {}, the state encodes {})", e, i,
                           obs[i], expect[i]);
      }
    }
  }
  return "";
}

}  // namespace gridppo::engine
