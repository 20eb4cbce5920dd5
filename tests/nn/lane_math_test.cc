// lanes::Exp and lanes::Log (lane_math.h) against std::exp and std::log, bit for bit: a sweep over the whole float
// range (every 61st bit pattern, both signs, so every exponent and the specials), every float in [-1, -0.5) and in
// [1, 2) and a run above -30 (the head's usual inputs), and special values one lane at a time among ordinary lanes.
#include "nn/lane_math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace gridppo::nn {
namespace {

#if defined(GRIDPPO_LANE_MATH)

float FromBits(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}
std::uint32_t Bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}
// A NaN matches a NaN (glibc may return either quiet payload); everything else bit for bit.
bool Same(float a, float b) { return (std::isnan(a) && std::isnan(b)) || Bits(a) == Bits(b); }

// Runs both functions on 16 floats at a time from `next`, counting mismatches (and reporting the first few).
template <typename Next>
int Sweep(Next&& next, std::uint64_t count) {
  int bad = 0;
  alignas(64) float x[16], e[16], l[16];
  for (std::uint64_t done = 0; done < count; done += 16) {
    for (float& v : x) v = next();
    _mm512_store_ps(e, lanes::Exp(_mm512_load_ps(x)));
    _mm512_store_ps(l, lanes::Log(_mm512_load_ps(x)));
    for (int k = 0; k < 16; ++k) {
      const bool exp_ok = Same(e[k], std::exp(x[k])), log_ok = Same(l[k], std::log(x[k]));
      if ((!exp_ok || !log_ok) && ++bad <= 5) {
        ADD_FAILURE() << std::hexfloat << "x = " << x[k] << (exp_ok ? "" : " exp") << (log_ok ? "" : " log")
                      << ": lanes " << e[k] << " / " << l[k] << ", std " << std::exp(x[k]) << " / " << std::log(x[k]);
      }
    }
  }
  return bad;
}

TEST(LaneMathTest, ExpAndLogAreStdsOverASweepOfEveryFloatRange) {
  std::uint64_t u = 0;
  EXPECT_EQ(Sweep([&] { return FromBits(static_cast<std::uint32_t>(u += 61)); }, (1ull << 32) / 61), 0);
}

TEST(LaneMathTest, ExpAndLogAreStdsOnEveryFloatNearTheirUsualInputs) {
  // exp's inputs are logits minus their max (<= 0, mostly in [-30, 0]); log's are sums of 1 to A exponentials.
  std::uint32_t a = Bits(-1.0f);
  EXPECT_EQ(Sweep([&] { return FromBits(a--); }, 1u << 23), 0);  // every float in [-1, -0.5)
  std::uint32_t b = Bits(1.0f);
  EXPECT_EQ(Sweep([&] { return FromBits(b++); }, 1u << 23), 0);  // every float in [1, 2)
  std::uint32_t c = Bits(-30.0f);
  EXPECT_EQ(Sweep([&] { return FromBits(c--); }, 1u << 21), 0);  // the floats just above -30
}

TEST(LaneMathTest, SpecialLanesAmongOrdinaryOnesAreStds) {
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<float> specials = {0.0f, -0.0f, 1.0f, -1.0f, inf, -inf, std::nanf(""), 88.0f, 88.72283f, 89.0f,
                                       -87.0f, -88.0f, -103.5f, -104.0f, -150.0f, 1e-40f, -1e-40f, 1e-45f,
                                       std::numeric_limits<float>::max(), std::numeric_limits<float>::min()};
  for (const float s : specials) {
    for (int lane = 0; lane < 16; ++lane) {
      int k = 0;
      EXPECT_EQ(Sweep([&] { return k++ == lane ? s : 0.5f + 0.1f * static_cast<float>(k); }, 16), 0)
          << "special " << s << " in lane " << lane;
    }
  }
}

#else

TEST(LaneMathTest, NotBuiltWithoutAvx512) {
  GTEST_SKIP() << "lane_math.h needs AVX-512 F and DQ at compile time; this build keeps the scalar calls";
}

#endif

}  // namespace
}  // namespace gridppo::nn
