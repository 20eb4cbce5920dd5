// expf and logf of 16 floats at once, with the bits of glibc's scalar ones: x [16 lanes] -> e^x, ln x [16 lanes].
//
// The categorical head (categorical.cc) takes seven exponentials and a logarithm per sample, and glibc's scalar
// calls were a tenth of a bf16 update. A vector version that rounded otherwise would move every learning figure, so
// these follow glibc's own algorithms (Szabolcs Nagy's, table-driven, evaluated in double; in glibc since 2.27,
// checked against Debian 12's 2.36) operation for operation in the build that glibc's ifunc runs on a CPU with
// AVX-512 (FMA and AVX2), `__expf_fma` and `__logf_fma`: the same tables and coefficients, the same fused and
// unfused steps, the same final rounding. (A tunable that masks AVX2 from the ifunc, or another libm, gives
// std::exp other bits; lane_math_test then fails, which is how it would show.) The
// figures below are glibc's (`__exp2f_data`, `__logf_data`). Lanes outside the main path (expf: |x| >= 88 or not
// finite; logf: 1, zero, subnormal, negative, infinite, NaN) are handed to std::exp / std::log themselves, so every
// lane is glibc's result. lane_math_test checks that bit for bit against std::exp and std::log over a sweep of the
// whole float range.
//
// Only with AVX-512 (F and DQ); elsewhere callers keep the scalar calls. Stateless: any thread.
#pragma once

#if defined(__AVX512F__) && defined(__AVX512DQ__)
#define GRIDPPO_LANE_MATH 1

#include <immintrin.h>

#include <cmath>
#include <cstdint>

namespace gridppo::nn::lanes {
namespace detail {

inline __m512d Double(std::uint64_t bits) {
  return _mm512_castsi512_pd(_mm512_set1_epi64(static_cast<long long>(bits)));
}

// expf: T[i] = bits of 2^(i/32), minus i << 47 (the part of the exponent that the index brings back).
alignas(64) inline constexpr std::uint64_t kExp2Table[32] = {
    0x3ff0000000000000, 0x3fefd9b0d3158574, 0x3fefb5586cf9890f, 0x3fef9301d0125b51, 0x3fef72b83c7d517b,
    0x3fef54873168b9aa, 0x3fef387a6e756238, 0x3fef1e9df51fdee1, 0x3fef06fe0a31b715, 0x3feef1a7373aa9cb,
    0x3feedea64c123422, 0x3feece086061892d, 0x3feebfdad5362a27, 0x3feeb42b569d4f82, 0x3feeab07dd485429,
    0x3feea47eb03a5585, 0x3feea09e667f3bcd, 0x3fee9f75e8ec5f74, 0x3feea11473eb0187, 0x3feea589994cce13,
    0x3feeace5422aa0db, 0x3feeb737b0cdc5e5, 0x3feec49182a3f090, 0x3feed503b23e255d, 0x3feee89f995ad3ad,
    0x3feeff76f2fb5e47, 0x3fef199bdd85529c, 0x3fef3720dcef9069, 0x3fef5818dcfba487, 0x3fef7c97337b9b5f,
    0x3fefa4afa2a490da, 0x3fefd0765b6e4540};
inline constexpr std::uint64_t kExpInvLn2N = 0x40471547652b82fe;  // 32 / ln 2
inline constexpr std::uint64_t kExpShift = 0x4338000000000000;    // 1.5 * 2^52: rounds to an integer
inline constexpr std::uint64_t kExpC0 = 0x3ebc6af84b912394, kExpC1 = 0x3f2ebfce50fac4f3,
                               kExpC2 = 0x3f962e42ff0c52d6;

// logf: for the 16 subintervals of [0x3f330000, 2 x that), 1/c and ln c.
alignas(64) inline constexpr std::uint64_t kLogInvC[16] = {
    0x3ff661ec79f8f3be, 0x3ff571ed4aaf883d, 0x3ff49539f0f010b0, 0x3ff3c995b0b80385, 0x3ff30d190c8864a5,
    0x3ff25e227b0b8ea0, 0x3ff1bb4a4a1a343f, 0x3ff12358f08ae5ba, 0x3ff0953f419900a7, 0x3ff0000000000000,
    0x3fee608cfd9a47ac, 0x3feca4b31f026aa0, 0x3feb2036576afce6, 0x3fe9c2d163a1aa2d, 0x3fe886e6037841ed,
    0x3fe767dcf5534862};
alignas(64) inline constexpr std::uint64_t kLogLogC[16] = {
    0xbfd57bf7808caade, 0xbfd2bef0a7c06ddb, 0xbfd01eae7f513a67, 0xbfcb31d8a68224e9, 0xbfc6574f0ac07758,
    0xbfc1aa2bc79c8100, 0xbfba4e76ce8c0e5e, 0xbfb1973c5a611ccc, 0xbfa252f438e10c1e, 0x0000000000000000,
    0x3faaa5aa5df25984, 0x3fbc5e53aa362eb4, 0x3fc526e57720db08, 0x3fcbc2860d224770, 0x3fd1058bc8a07ee1,
    0x3fd4043057b6ee09};
inline constexpr std::uint64_t kLogLn2 = 0x3fe62e42fefa39ef;
inline constexpr std::uint64_t kLogA0 = 0xbfd00ea348b88334, kLogA1 = 0x3fd5575b0be00b6a,
                               kLogA2 = 0xbfdffffef20a4123;

inline __m512i Load(const std::uint64_t* p) { return _mm512_load_si512(p); }

// One half (8 lanes) of expf's main path, in double: e^x = 2^(k/32) * 2^(r/32) with k = round(x * 32 / ln 2).
inline __m256 ExpHalf(__m256 xf) {
  const __m512d xd = _mm512_cvtps_pd(xf);
  const __m512d inv_ln2_n = Double(kExpInvLn2N), shift = Double(kExpShift);
  const __m512d z = _mm512_fmadd_pd(inv_ln2_n, xd, shift);
  const __m512i ki = _mm512_castpd_si512(z);
  const __m512d kd = _mm512_sub_pd(z, shift);
  const __m512d r = _mm512_fmsub_pd(inv_ln2_n, xd, kd);
  const __m512i i = _mm512_and_si512(ki, _mm512_set1_epi64(31));
  const __m512i low = _mm512_permutex2var_epi64(Load(kExp2Table), i, Load(kExp2Table + 8));
  const __m512i high = _mm512_permutex2var_epi64(Load(kExp2Table + 16), i, Load(kExp2Table + 24));
  const __m512i t = _mm512_mask_blend_epi64(_mm512_test_epi64_mask(i, _mm512_set1_epi64(16)), low, high);
  const __m512d s = _mm512_castsi512_pd(_mm512_add_epi64(t, _mm512_slli_epi64(ki, 47)));
  const __m512d p = _mm512_fmadd_pd(r, Double(kExpC0), Double(kExpC1));
  const __m512d r2 = _mm512_mul_pd(r, r);
  __m512d y = _mm512_fmadd_pd(r, Double(kExpC2), _mm512_set1_pd(1.0));
  y = _mm512_fmadd_pd(p, r2, y);
  return _mm512_cvtpd_ps(_mm512_mul_pd(y, s));
}

// One half of logf's main path: x = 2^k z, z near c, ln x = k ln 2 + ln c + log1p(z / c - 1).
inline __m256 LogHalf(__m256i ix) {
  const __m256i tmp = _mm256_sub_epi32(ix, _mm256_set1_epi32(0x3f330000));
  const __m512i i = _mm512_cvtepi32_epi64(_mm256_and_si256(_mm256_srli_epi32(tmp, 19), _mm256_set1_epi32(15)));
  const __m512d kd = _mm512_cvtepi32_pd(_mm256_srai_epi32(tmp, 23));
  const __m256i iz = _mm256_sub_epi32(ix, _mm256_and_si256(tmp, _mm256_set1_epi32(static_cast<int>(0xff800000u))));
  const __m512d z = _mm512_cvtps_pd(_mm256_castsi256_ps(iz));
  const __m512d invc = _mm512_castsi512_pd(_mm512_permutex2var_epi64(Load(kLogInvC), i, Load(kLogInvC + 8)));
  const __m512d logc = _mm512_castsi512_pd(_mm512_permutex2var_epi64(Load(kLogLogC), i, Load(kLogLogC + 8)));
  const __m512d r = _mm512_fmadd_pd(z, invc, _mm512_set1_pd(-1.0));
  const __m512d y0 = _mm512_fmadd_pd(kd, Double(kLogLn2), logc);
  __m512d q = _mm512_fmadd_pd(r, Double(kLogA1), Double(kLogA2));
  const __m512d r2 = _mm512_mul_pd(r, r);
  const __m512d y0r = _mm512_add_pd(r, y0);
  q = _mm512_fmadd_pd(r2, Double(kLogA0), q);
  return _mm512_cvtpd_ps(_mm512_fmadd_pd(r2, q, y0r));
}

// The lanes in `special` from f, the scalar call, as glibc computes them off its main path.
template <typename F>
inline __m512 Scalar(__m512 x, __m512 y, __mmask16 special, F&& f) {
  alignas(64) float in[16], out[16];
  _mm512_store_ps(in, x);
  _mm512_store_ps(out, y);
  for (int l = 0; l < 16; ++l) {
    if ((special >> l) & 1) out[l] = f(in[l]);
  }
  return _mm512_load_ps(out);
}

inline __m512 Join(__m256 low, __m256 high) {
  return _mm512_insertf32x8(_mm512_castps256_ps512(low), high, 1);
}

}  // namespace detail

// std::exp of each lane, bit for bit.
inline __m512 Exp(__m512 x) {
  const __m512i ix = _mm512_castps_si512(x);
  const __m512i abstop = _mm512_and_si512(_mm512_srli_epi32(ix, 20), _mm512_set1_epi32(0x7ff));
  const __mmask16 special = _mm512_cmpgt_epu32_mask(abstop, _mm512_set1_epi32(0x42a));
  const __m512 y =
      detail::Join(detail::ExpHalf(_mm512_castps512_ps256(x)), detail::ExpHalf(_mm512_extractf32x8_ps(x, 1)));
  if (special == 0) return y;
  return detail::Scalar(x, y, special, [](float v) { return std::exp(v); });
}

// std::log of each lane, bit for bit.
inline __m512 Log(__m512 x) {
  const __m512i ix = _mm512_castps_si512(x);
  const __mmask16 special =
      _mm512_cmpeq_epi32_mask(ix, _mm512_set1_epi32(0x3f800000)) |
      _mm512_cmpgt_epu32_mask(_mm512_sub_epi32(ix, _mm512_set1_epi32(0x00800000)), _mm512_set1_epi32(0x7effffff));
  const __m512 y =
      detail::Join(detail::LogHalf(_mm512_castsi512_si256(ix)), detail::LogHalf(_mm512_extracti64x4_epi64(ix, 1)));
  if (special == 0) return y;
  return detail::Scalar(x, y, special, [](float v) { return std::log(v); });
}

}  // namespace gridppo::nn::lanes

#endif
