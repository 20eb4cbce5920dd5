// x / d for float x, with one float divisor d shared by many x (Adam's sqrt(bc2) over every parameter): a multiply
// by 1/d in double, rounded to float, instead of a float division. The result has the division's bits.
//
// Why it is exact: let q = x * RN(1/d), both in double (53 bits); its relative error is below 2^-52. A float
// quotient x / d is never a midpoint m between two normal floats (m's significand has 25 bits with the last one
// set, so d * m has more bits than x), and x - d * m is a nonzero multiple of the smaller of x's ulp and
// ulp(d) * ulp(m), so |x / d - m| > 2^-49 * m. Hence q lies on the same side of every midpoint as x / d, and rounding
// it to float gives the correctly rounded quotient. The argument needs the quotient to be 0, infinite, NaN or a
// normal float (|x / d| >= 2^-126): subnormal quotients can sit exactly on a midpoint. FixedDivisorTest checks
// whole binades of x against the division.
//
// A value type: any thread may use a const one.
#pragma once
#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif

namespace gridppo::nn {

class FixedDivisor {
 public:
  // d: a normal, finite, nonzero float.
  explicit FixedDivisor(float d) : reciprocal_(1.0 / static_cast<double>(d)) {}

  // x / d as float division rounds it, where |x / d| is 0, >= 2^-126, infinite or NaN.
  float Divide(float x) const { return static_cast<float>(static_cast<double>(x) * reciprocal_); }

#if defined(__AVX512F__)
  __m512 Divide(__m512 x) const {
    const __m512d r = _mm512_set1_pd(reciprocal_);
    const __m256 lo = _mm512_cvtpd_ps(_mm512_mul_pd(_mm512_cvtps_pd(_mm512_castps512_ps256(x)), r));
    const __m256 hi = _mm512_cvtpd_ps(
        _mm512_mul_pd(_mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(x), 1))), r));
    return _mm512_castpd_ps(_mm512_insertf64x4(_mm512_castps_pd(_mm512_castps256_ps512(lo)), _mm256_castps_pd(hi), 1));
  }
#endif
#if defined(__AVX2__)
  __m256 Divide(__m256 x) const {
    const __m256d r = _mm256_set1_pd(reciprocal_);
    const __m128 lo = _mm256_cvtpd_ps(_mm256_mul_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(x)), r));
    const __m128 hi = _mm256_cvtpd_ps(_mm256_mul_pd(_mm256_cvtps_pd(_mm256_extractf128_ps(x, 1)), r));
    return _mm256_insertf128_ps(_mm256_castps128_ps256(lo), hi, 1);
  }
#endif

 private:
  double reciprocal_;
};

}  // namespace gridppo::nn
