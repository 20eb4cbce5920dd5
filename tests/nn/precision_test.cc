// nn/precision.h: the names, and the rule `reproduce --precision auto` follows (FasterPrecision): bf16 only on a CPU
// with AVX512_BF16 that issues vdpbf16ps as often as a float32 FMA (AMD families 0x19 and 0x1A), float32 on every
// other CPU.
#include "nn/precision.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace gridppo::nn {
namespace {

TEST(PrecisionTest, NamesRoundTripAndAnUnknownOneIsRefused) {
  for (Precision p : {Precision::kFloat32, Precision::kBf16}) EXPECT_EQ(ParsePrecision(ToString(p)), p);
  try {
    ParsePrecision("fp16");
    ADD_FAILURE() << "fp16 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "nn.precision must be one of float32, bf16 (got 'fp16')");
  }
}

TEST(PrecisionTest, Bf16IsTheFasterOnlyWithTheFeatureOnTheMeasuredAmdFamilies) {
  EXPECT_EQ(FasterPrecision(true, true, 0x19), Precision::kBf16);       // AMD Zen 4
  EXPECT_EQ(FasterPrecision(false, true, 0x19), Precision::kFloat32);   // Zen 3: no AVX512_BF16
  EXPECT_EQ(FasterPrecision(true, false, 6), Precision::kFloat32);      // Intel Xeon: two 512-bit FMAs per cycle
  EXPECT_EQ(FasterPrecision(true, true, 0x1A), Precision::kBf16);       // Zen 5: two vdpbf16ps per cycle
  EXPECT_EQ(FasterPrecision(false, true, 0x1A), Precision::kFloat32);
  EXPECT_EQ(FasterPrecision(true, true, 0x17), Precision::kFloat32);    // Zen 2: no AVX-512, unmeasured
  EXPECT_EQ(FasterPrecision(true, true, 0x1B), Precision::kFloat32);    // later families: unmeasured
  EXPECT_EQ(FasterPrecision(false, false, 6), Precision::kFloat32);
}

TEST(PrecisionTest, ThisCpuGetsBf16OnlyWhereItRunsTheKernels) {
  if (FasterPrecision() == Precision::kBf16) {
    EXPECT_TRUE(CpuHasBf16());
  }
  const ScopedCpuBf16Override lacks(false);
  EXPECT_EQ(FasterPrecision(), Precision::kFloat32);
}

}  // namespace
}  // namespace gridppo::nn
