// nn/fixed_divisor.h: x * (1/d) in double, rounded to float, has the bits of the float division x / d: for every x of
// a whole binade over the divisors Adam uses (sqrt of its bias correction), and for random x of any exponent over
// those and others chosen to be awkward.
#include "nn/fixed_divisor.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace gridppo::nn {
namespace {

// Adam's divisors: sqrt(1 - 0.999^t), as adam.cc rounds it, at steps from the first to a long run's (from about step
// 16628 on it rounds to 1, where the multiply is exact).
std::vector<float> AdamDivisors() {
  std::vector<float> d;
  for (double t : {1.0, 2.0, 3.0, 7.0, 64.0, 640.0, 4736.0, 12000.0, 47360.0}) {
    d.push_back(static_cast<float>(std::sqrt(1.0 - std::pow(0.999, t))));
  }
  return d;
}

// Others: the binade's edges, significands of odd patterns, the extremes, and random normal floats of any exponent.
std::vector<float> OtherDivisors() {
  std::vector<float> d;
  for (float x : {1.0f, std::nextafter(1.0f, 2.0f), std::nextafter(2.0f, 1.0f), 3.0f, 0.1f, 1e-5f, 7.0f / 9.0f,
                  std::numeric_limits<float>::min(), std::numeric_limits<float>::max() / 4}) {
    d.push_back(x);
  }
  std::mt19937 rng(7);
  for (int i = 0; i < 16; ++i) {
    const uint32_t bits = (static_cast<uint32_t>(1 + rng() % 253) << 23) | (rng() & 0x7FFFFF);  // normal, positive
    d.push_back(std::bit_cast<float>(bits));
  }
  return d;
}

// Every float of [lo, 2 lo) once: the 2^23 significands of one binade.
std::vector<float> Binade(float lo) {
  std::vector<float> x(1u << 23);
  const uint32_t base = std::bit_cast<uint32_t>(lo);
  for (uint32_t s = 0; s < x.size(); ++s) x[s] = std::bit_cast<float>(base + s);
  return x;
}

// The first index where Divide (scalar, and the vector widths this build has) differs from x / d, or -1.
std::ptrdiff_t FirstMismatch(const FixedDivisor& f, float d, const std::vector<float>& x) {
  std::vector<float> out(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) out[i] = f.Divide(x[i]);
#if defined(__AVX512F__)
  std::vector<float> wide(x.size());
  for (std::size_t i = 0; i + 16 <= x.size(); i += 16) _mm512_storeu_ps(&wide[i], f.Divide(_mm512_loadu_ps(&x[i])));
#endif
#if defined(__AVX2__)
  std::vector<float> narrow(x.size());
  for (std::size_t i = 0; i + 8 <= x.size(); i += 8) _mm256_storeu_ps(&narrow[i], f.Divide(_mm256_loadu_ps(&x[i])));
#endif
  for (std::size_t i = 0; i < x.size(); ++i) {
    const uint32_t want = std::bit_cast<uint32_t>(x[i] / d);
    bool same = std::bit_cast<uint32_t>(out[i]) == want;
#if defined(__AVX512F__)
    same &= i / 16 * 16 + 16 > x.size() || std::bit_cast<uint32_t>(wide[i]) == want;
#endif
#if defined(__AVX2__)
    same &= i / 8 * 8 + 8 > x.size() || std::bit_cast<uint32_t>(narrow[i]) == want;
#endif
    if (!same) return static_cast<std::ptrdiff_t>(i);
  }
  return -1;
}

TEST(FixedDivisorTest, EveryFloatOfABinadeOverAdamsDivisorsGetsTheDivisionsBits) {
  // The quotient's rounding depends on x's significand, not its exponent, while the quotient stays normal.
  const std::vector<float> x = Binade(1.0f);
  for (float d : AdamDivisors()) {
    const std::ptrdiff_t at = FirstMismatch(FixedDivisor(d), d, x);
    EXPECT_EQ(at, -1) << "d = " << d << ", x = " << (at >= 0 ? x[static_cast<std::size_t>(at)] : 0.0f);
  }
}

TEST(FixedDivisorTest, RandomFloatsWithNormalQuotientsGetTheDivisionsBits) {
  std::mt19937 rng(11);
  std::vector<float> divisors = AdamDivisors(), others = OtherDivisors();
  divisors.insert(divisors.end(), others.begin(), others.end());
  for (float d : divisors) {
    std::vector<float> x;
    while (x.size() < (1u << 16)) {
      const float v = std::bit_cast<float>(static_cast<uint32_t>(rng()));
      const float q = std::fabs(v / d);
      if (std::isfinite(v) && q >= std::numeric_limits<float>::min() && std::isfinite(q)) x.push_back(v);
    }
    const std::ptrdiff_t at = FirstMismatch(FixedDivisor(d), d, x);
    EXPECT_EQ(at, -1) << "d = " << d << ", x = " << (at >= 0 ? x[static_cast<std::size_t>(at)] : 0.0f);
  }
}

TEST(FixedDivisorTest, ZerosInfinitiesAndNaNsComeOutAsFromTheDivision) {
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> x{0.0f, -0.0f, inf, -inf, std::numeric_limits<float>::quiet_NaN(), 1.0f, -1.0f, 2.0f};
  x.resize(16, 0.5f);  // one whole vector of either width
  for (float d : {0.7f, 3.0f}) {
    const FixedDivisor f(d);
    std::vector<std::vector<float>> got{{}};
    for (float v : x) got[0].push_back(f.Divide(v));
#if defined(__AVX512F__)
    got.emplace_back(16);
    _mm512_storeu_ps(got.back().data(), f.Divide(_mm512_loadu_ps(x.data())));
#endif
#if defined(__AVX2__)
    got.emplace_back(16);
    for (int h = 0; h < 16; h += 8) _mm256_storeu_ps(got.back().data() + h, f.Divide(_mm256_loadu_ps(x.data() + h)));
#endif
    for (const std::vector<float>& path : got) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        const float want = x[i] / d;
        if (std::isnan(want)) {
          EXPECT_TRUE(std::isnan(path[i]));
        } else {
          EXPECT_EQ(std::bit_cast<uint32_t>(path[i]), std::bit_cast<uint32_t>(want)) << x[i] << " / " << d;
        }
      }
    }
  }
}

// The limit the header states: x = 49 k 2^-149 (odd k) over d = 98 is exactly the midpoint k 2^-150 of the subnormal
// grid. The division rounds it to even; the double product, 1/98's rounding error times a significand near 2, can
// land a double's ulp past it and round away. Adam never gets there: its quotients are
// sqrt(v) / sqrt(bc2) >= sqrt(v) >= 2^-74.5, or 0.
TEST(FixedDivisorTest, SubnormalQuotientsAreOutsideTheContract) {
  const float d = 98.0f;
  const FixedDivisor f(d);
  int differ = 0;
  for (int k = 1; 49 * k < (1 << 24); k += 2) {
    const float x = std::ldexp(static_cast<float>(49 * k), -149);
    differ += std::bit_cast<uint32_t>(f.Divide(x)) != std::bit_cast<uint32_t>(x / d);
  }
  EXPECT_GT(differ, 0) << "every midpoint rounded as the division does: the header's caveat is out of date";
}

}  // namespace
}  // namespace gridppo::nn
