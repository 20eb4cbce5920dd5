// Cell encoder: the permute encoder (EncodeCellsVbmi) and the word encoder (EncodeCellsWords) against the scalar
// reference, byte for byte, on random planes of every size, every pose (the border and the plane's edge included,
// where the window's loads are clamped or masked), every direction, with and without occlusion, and with anything
// in hand. The golden traces check them against Minigrid itself (golden_more_test); this pins the implementations
// to each other where no trace goes, and the process_vis table to VisibleRow on every input.
#include "engine/cell_encoder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <random>
#include <vector>

namespace gridppo::engine::detail {
namespace {

// `encode` (an encoder with EncodeCellsScalar's signature) against the scalar reference on `cases` random states.
template <int V, typename Encode>
void ExpectEncoderMatchesScalar(uint64_t seed, int cases, Encode encode) {
  std::mt19937_64 rng(seed);
  // The plane alone in its allocation, so a load past either end would leave it.
  std::vector<uint8_t> plane(kPlaneCells);
  std::vector<uint8_t> want(3 * V * V), got(3 * V * V);
  int differing = 0;
  for (int n = 0; n < cases; ++n) {
    const int size = 5 + static_cast<int>(rng() % (kPlaneSide - 4));
    // Every code anywhere in the plane, also past the grid, where the encoder must read walls.
    for (uint8_t& c : plane) c = static_cast<uint8_t>(rng() % kNumCellCodes);
    const int ax = static_cast<int>(rng() % size), ay = static_cast<int>(rng() % size);
    const int dir = static_cast<int>(rng() % 4);
    const uint8_t carrying = rng() % 2 ? kCellEmpty : KeyCell(static_cast<int>(rng() % kNumColors));
    const bool see_through = rng() % 2;
    EncodeCellsScalar<V>(plane.data(), size, ax, ay, dir, carrying, see_through, want.data());
    std::fill(got.begin(), got.end(), 0xee);
    encode(plane.data(), size, ax, ay, dir, carrying, see_through, got.data());
    if (got != want && ++differing <= 3) {
      ADD_FAILURE() << "V=" << V << " size=" << size << " pose=(" << ax << "," << ay << "," << dir
                    << ") see_through=" << see_through << " carrying=" << int{carrying};
    }
  }
  EXPECT_EQ(differing, 0) << "of " << cases;
}

template <int V>
void ExpectPermuteEncoderMatchesScalar(int cases) {
#if defined(GRIDPPO_CELL_ENCODER_VBMI)
  ExpectEncoderMatchesScalar<V>(20261217 + V, cases, EncodeCellsVbmi<V>);
#else
  (void)cases;
  GTEST_SKIP() << "the permute encoder is not built here (no AVX-512 VBMI/BMI2 target)";
#endif
}

// The word encoder (view 7) runs in every build, so it is checked in every build, on the same kind of states.
TEST(CellEncoderTest, WordEncoderMatchesTheScalarOne) {
  ExpectEncoderMatchesScalar<7>(20261220, 200000, EncodeCellsWords);
}

TEST(CellEncoderTest, OpaqueBitsMarkEveryOpaqueCodeAndNothingElse) {
  std::mt19937_64 rng(11);
  for (int n = 0; n < 2000; ++n) {
    uint64_t rows[8];
    for (uint64_t& w : rows) {
      w = 0;
      for (int b = 0; b < 8; ++b) w |= static_cast<uint64_t>(rng() % kNumCellCodes) << (8 * b);
    }
    uint64_t want = 0;
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j)
        want |= static_cast<uint64_t>(kCellTable[(rows[i] >> (8 * j)) & 0xFF].opaque) << (8 * i + j);
    ASSERT_EQ(OpaqueBits(rows), want) << n;
  }
}

TEST(CellEncoderTest, ByteAndBitTransposesAreTransposes) {
  std::mt19937_64 rng(7);
  for (int n = 0; n < 100; ++n) {
    uint64_t m[8], t[8];
    for (uint64_t& w : m) w = rng();
    std::copy(std::begin(m), std::end(m), std::begin(t));
    TransposeBytes8(t);
    const uint64_t bits = m[0], tb = TransposeBits8(bits);
    for (int r = 0; r < 8; ++r) {
      for (int c = 0; c < 8; ++c) {
        ASSERT_EQ((t[c] >> (8 * r)) & 0xFF, (m[r] >> (8 * c)) & 0xFF) << r << "," << c;
        ASSERT_EQ((tb >> (8 * c + r)) & 1, (bits >> (8 * r + c)) & 1) << r << "," << c;
      }
    }
  }
}

TEST(CellEncoderTest, PermuteEncoderMatchesTheScalarOneView7) { ExpectPermuteEncoderMatchesScalar<7>(200000); }
TEST(CellEncoderTest, PermuteEncoderMatchesTheScalarOneView5) { ExpectPermuteEncoderMatchesScalar<5>(50000); }
TEST(CellEncoderTest, PermuteEncoderMatchesTheScalarOneView3) { ExpectPermuteEncoderMatchesScalar<3>(20000); }

TEST(CellEncoderTest, TheVisibleRowTableIsVisibleRowForEveryInput) {
  int differing = 0;
  for (uint32_t transparent = 0; transparent < 128; ++transparent) {
    for (uint32_t seeds = 0; seeds < 128; ++seeds) {
      uint32_t want_seeds = seeds, got_seeds = seeds;
      const uint32_t want = VisibleRow<7>(transparent, want_seeds);
      const uint32_t got = VisibleRowFast<7>(transparent, got_seeds);
      differing += (got != want) | (got_seeds != want_seeds);
    }
  }
  EXPECT_EQ(differing, 0) << "of 16384 (transparent, seeds) pairs";
}

TEST(CellEncoderTest, ThisBuildEncodesWithThePermutesWhereTheTargetHasThem) {
#if defined(__AVX512VBMI__) && defined(__AVX512BW__) && defined(__BMI2__)
  EXPECT_TRUE(kCellEncoderVbmi);
#else
  EXPECT_FALSE(kCellEncoderVbmi);
#endif
}

}  // namespace
}  // namespace gridppo::engine::detail
