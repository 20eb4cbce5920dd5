// The live input rows of a training pass; see input_rows.h for why skipping the others is exact.
#include "nn/input_rows.h"

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <cstring>

#include "nn/dense_forward.h"

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace gridppo::nn {

InputRows::InputRows(int dim)
    : dim_(dim), rows_(static_cast<std::size_t>(dim)), seen_(static_cast<std::size_t>(dim), 1u) {
  for (int i = 0; i < dim; ++i) rows_[static_cast<std::size_t>(i)] = i;
  Plan();
}

void InputRows::Reset(int dim) {
  assert(dim >= 0);
  dim_ = dim;
  seen_.assign(static_cast<std::size_t>(dim), 0u);
  rows_.clear();
  Plan();
}

void InputRows::Observe(const float* obs, std::size_t n) {
  const auto d = static_cast<std::size_t>(dim_);
  // Bits, not float compares: the OR loop vectorizes, and a NaN counts as live.
  for (std::size_t c = 0; c < n; ++c) {
    const float* col = obs + c * d;
    for (std::size_t i = 0; i < d; ++i) {
      std::uint32_t bits;
      std::memcpy(&bits, col + i, sizeof bits);
      seen_[i] |= bits & 0x7fffffffu;
    }
  }
  rows_.clear();
  for (int i = 0; i < dim_; ++i) {
    if (seen_[static_cast<std::size_t>(i)] != 0) rows_.push_back(i);
  }
  Plan();
}

void InputRows::Plan() {
  const auto chunks = static_cast<std::size_t>((dim_ + 7) / 8);
  first_.assign(chunks, 0);
  live_.assign(chunks, 0);
  std::array<int, 8> dead;
  dead.fill(7);
  lane_.assign(chunks, dead);
  int j = 0;
  for (std::size_t t = 0; t < chunks; ++t) {
    first_[t] = j;
    for (; j < count() && static_cast<std::size_t>(rows_[static_cast<std::size_t>(j)]) / 8 == t; ++j) {
      const auto r = static_cast<std::size_t>(rows_[static_cast<std::size_t>(j)] % 8);
      lane_[t][r] = j - first_[t];
      ++live_[t];
    }
  }
}

void InputRows::Select(const float* x, float* out) const {
  for (std::size_t j = 0; j < rows_.size(); ++j) out[j] = x[rows_[j]];
}

void InputRows::CompactPacked(float* packed, int out) const {
  const auto ldw = static_cast<std::size_t>(PaddedWidth(out));
  // rows_[j] >= j, so moving the rows up in ascending order never overwrites one still to be read.
  for (std::size_t j = 0; j < rows_.size(); ++j) {
    const auto from = static_cast<std::size_t>(rows_[j]);
    if (from != j) std::memcpy(packed + j * ldw, packed + from * ldw, ldw * sizeof(float));
  }
  if (!all()) std::memmove(packed + rows_.size() * ldw, packed + static_cast<std::size_t>(dim_) * ldw, ldw * sizeof(float));
}

void InputRows::Expand(const float* compact, int out, float* grad_wt) const {
  const auto d = static_cast<std::size_t>(dim_), k = rows_.size();
#if defined(__AVX2__)
  // A chunk's live rows are consecutive in the compact column, so each chunk is one load of its live_[t] lanes
  // (masked: nothing past the column is read, and the other lanes are +0) and one permute into place.
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const std::size_t chunks = first_.size();
  const int tail = dim_ - 8 * static_cast<int>(chunks - 1);  // rows of the last chunk, 1..8
  const __m256i tail_mask = _mm256_cmpgt_epi32(_mm256_set1_epi32(tail), iota);
  for (int o = 0; o < out; ++o) {
    float* dst = grad_wt + static_cast<std::size_t>(o) * d;
    const float* src = compact + static_cast<std::size_t>(o) * k;
    for (std::size_t t = 0; t < chunks; ++t) {
      const __m256i take = _mm256_cmpgt_epi32(_mm256_set1_epi32(live_[t]), iota);
      const __m256i lanes = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lane_[t].data()));
      const __m256 r = _mm256_permutevar8x32_ps(_mm256_maskload_ps(src + first_[t], take), lanes);
      if (t + 1 < chunks) {
        _mm256_storeu_ps(dst + 8 * t, r);
      } else {
        _mm256_maskstore_ps(dst + 8 * t, tail_mask, r);
      }
    }
  }
#else
  for (int o = 0; o < out; ++o) {
    float* dst = grad_wt + static_cast<std::size_t>(o) * d;
    const float* src = compact + static_cast<std::size_t>(o) * k;
    std::fill(dst, dst + d, 0.0f);
    for (std::size_t j = 0; j < k; ++j) dst[rows_[j]] = src[j];
  }
#endif
}

}  // namespace gridppo::nn
