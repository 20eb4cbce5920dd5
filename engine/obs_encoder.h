// Obs encoder: (GridBatch walls, agent pose) -> uint8 [view, view, 3] image, flat index (i * view + j) * 3 + c,
// exactly as Minigrid's gen_obs (see FORMAT.md / OCCLUSION.md in the golden data).
//
// Fast path: for a fixed view column i, the view_size cells are consecutive bits of one padded row or column mask
// (forward or reversed depending on the direction), and their bytes are contiguous in the obs. With AVX-512 BITALG
// (views up to 7), the view's masks are shifted into one 64-bit word and each obs byte picks its cell's bit from it
// (vpshufbitqmb), 64 bytes at a time; elsewhere one table lookup writes a whole view column. Then the goal cell is
// patched where it is seen. Occlusion runs the closure form of Grid.process_vis on view_size-bit row masks and
// transposes the visible bits to columns, which mask the bytes: no branch on the walls.
#pragma once
#include <cstdint>

#include "engine/grid_batch.h"

namespace gridppo::engine {

// Minigrid (object, color, state) triples of the three cell kinds in RobotToExit, and of an unseen cell.
inline constexpr uint8_t kEmptyCell[3] = {1, 0, 0};
inline constexpr uint8_t kWallCell[3] = {2, 5, 0};
inline constexpr uint8_t kGoalCell[3] = {8, 1, 0};

// Writes env's current obs to out[0 .. ObsSize()). Dispatches on view_size once per call.
void EncodeObs(const GridBatch& batch, int env, uint8_t* out);

// Straightforward per-cell encoder (world lookup, process_vis sweeps as written in Minigrid); the oracle for tests
// and the "before" of the encoder benchmark.
void EncodeObsReference(const GridBatch& batch, int env, uint8_t* out);

namespace detail {
// Template form used by the step kernel so the dispatch happens once per block.
template <int V>
void EncodeObsFixed(const GridBatch& batch, int env, uint8_t* out);
}  // namespace detail

}  // namespace gridppo::engine
