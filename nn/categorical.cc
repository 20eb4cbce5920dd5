// Categorical action head; see categorical.h.
#include "nn/categorical.h"

#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "nn/lane_math.h"

namespace gridppo::nn {
namespace {

#if defined(GRIDPPO_LANE_MATH)
// 16 columns at a time, one lane per column: each lane runs its column's scalar steps in the same order, with
// glibc's expf and logf bits (lane_math.h), so every column's numbers are the scalar loop's. A block of columns
// with a non-finite entry goes through the scalar loop instead, which is where the infinities' corner cases live.
constexpr int kLanes = 16;
constexpr Eigen::Index kMaxLaneActions = 32;  // registers kept per block; wider heads take the scalar loop

// Whether a matrix's blocks can run in lanes: its column offsets 0..15 x stride fit the gathers' 32-bit indices.
bool LanesFit(Eigen::Index rows, Eigen::Index stride) {
  return rows <= kMaxLaneActions && stride <= (std::numeric_limits<std::int32_t>::max() - rows) / kLanes;
}
__m512i ColumnOffsets(Eigen::Index stride) {
  return _mm512_mullo_epi32(_mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
                            _mm512_set1_epi32(static_cast<int>(stride)));
}
// Rows 0..n-1 of the block's 16 columns; false if any entry is infinite or NaN.
bool GatherFinite(const float* block, __m512i offsets, Eigen::Index n, __m512* rows) {
  __mmask16 bad = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    rows[j] = _mm512_i32gather_ps(offsets, block + j, 4);
    bad |= _mm512_fpclass_ps_mask(rows[j], 0x99);  // QNaN, SNaN, +Inf, -Inf
  }
  return bad == 0;
}
void Scatter(float* block, __m512i offsets, Eigen::Index n, const __m512* rows) {
  for (Eigen::Index j = 0; j < n; ++j) _mm512_i32scatter_ps(block + j, offsets, rows[j], 4);
}
#endif

// One column of LogSoftmax, the reference the lanes follow.
template <typename In, typename Out>
void LogSoftmaxColumn(const In& z, Out&& out) {
  const Eigen::Index n = z.rows();
  const float m = z.maxCoeff();
  // torch.logsumexp: max + log(sum(exp(z - max))); an infinite max is not subtracted (would give nan).
  const float shift = std::isinf(m) ? 0.0f : m;
  float sum = 0.0f;
  for (Eigen::Index j = 0; j < n; ++j) sum += std::exp(z[j] - shift);
  const float lse = std::log(sum) + shift;
  for (Eigen::Index j = 0; j < n; ++j) out[j] = z[j] - lse;
}

}  // namespace

void LogSoftmax(const ConstMatrixRef& logits, MatrixRef logp) {
  const Eigen::Index n = logits.rows(), cols = logits.cols();
  Eigen::Index c = 0;
#if defined(GRIDPPO_LANE_MATH)
  if (LanesFit(n, logits.outerStride()) && LanesFit(n, logp.outerStride())) {
    const __m512i in_offsets = ColumnOffsets(logits.outerStride()), out_offsets = ColumnOffsets(logp.outerStride());
    __m512 z[kMaxLaneActions];
    for (; c + kLanes <= cols; c += kLanes) {
      if (!GatherFinite(logits.col(c).data(), in_offsets, n, z)) {
        for (Eigen::Index k = c; k < c + kLanes; ++k) LogSoftmaxColumn(logits.col(k), logp.col(k));
        continue;
      }
      __m512 m = z[0];
      for (Eigen::Index j = 1; j < n; ++j) m = _mm512_max_ps(m, z[j]);
      __m512 sum = _mm512_setzero_ps();
      for (Eigen::Index j = 0; j < n; ++j) sum = _mm512_add_ps(sum, lanes::Exp(_mm512_sub_ps(z[j], m)));
      const __m512 lse = _mm512_add_ps(lanes::Log(sum), m);
      for (Eigen::Index j = 0; j < n; ++j) z[j] = _mm512_sub_ps(z[j], lse);
      Scatter(logp.col(c).data(), out_offsets, n, z);
    }
  }
#endif
  for (; c < cols; ++c) LogSoftmaxColumn(logits.col(c), logp.col(c));
}

void LogProb(const ConstMatrixRef& logp, std::span<const std::int32_t> actions, std::span<float> out) {
  assert(static_cast<Eigen::Index>(actions.size()) == logp.cols() && out.size() == actions.size());
  for (std::size_t i = 0; i < actions.size(); ++i) {
    assert(actions[i] >= 0 && actions[i] < logp.rows());
    out[i] = logp(actions[i], static_cast<Eigen::Index>(i));
  }
}

namespace {

// torch's Categorical.probs = softmax(normalized logits): renormalized once more, which matters only when float32
// absorbed log(sum) into a huge max (e.g. all logits -1e30: logp = 0 everywhere, probs = 1/A).
template <typename Col>
void Probs(const Col& logp, float* p) {
  const Eigen::Index n = logp.rows();
  const float m = logp.maxCoeff();
  float sum = 0.0f;
  for (Eigen::Index j = 0; j < n; ++j) sum += (p[j] = std::exp(logp[j] - m));
  for (Eigen::Index j = 0; j < n; ++j) p[j] /= sum;
}

constexpr int kMaxInlineActions = 64;

// p = softmax of column c, returns H = -sum clamp(l_j, float_min) * p_j (torch's Categorical.entropy).
float ColumnProbsAndEntropy(const ConstMatrixRef& logp, Eigen::Index c, float* p) {
  constexpr float kMin = std::numeric_limits<float>::lowest();
  Probs(logp.col(c), p);
  float h = 0.0f;
  // One fused step per row, written out: left as h -= a * p, the compiler vectorizes the products of the first 8
  // or 16 rows and fuses only the rest, so the rounding would depend on the action count and on the build.
  for (Eigen::Index j = 0; j < logp.rows(); ++j) h = std::fma(-std::max(logp(j, c), kMin), p[j], h);
  return h;
}

// One column of probabilities: on the stack for the usual action counts, on the heap beyond kMaxInlineActions.
class ProbScratch {
 public:
  explicit ProbScratch(Eigen::Index rows) {
    if (rows > kMaxInlineActions) {
      heap_.resize(static_cast<std::size_t>(rows));
      p_ = heap_.data();
    }
  }
  float* data() { return p_; }

 private:
  float stack_[kMaxInlineActions];
  std::vector<float> heap_;
  float* p_ = stack_;
};

}  // namespace

void Entropy(const ConstMatrixRef& logp, std::span<float> out) {
  ProbScratch scratch(logp.rows());
  for (Eigen::Index c = 0; c < logp.cols(); ++c) {
    out[static_cast<std::size_t>(c)] = ColumnProbsAndEntropy(logp, c, scratch.data());
  }
}

void CategoricalBackward(const ConstMatrixRef& logp, std::span<const std::int32_t> actions,
                         std::span<const float> c_logp, std::span<const float> c_entropy, MatrixRef dlogits) {
  constexpr float kMin = std::numeric_limits<float>::lowest();
  ProbScratch scratch(logp.rows());
  float* p = scratch.data();
  for (Eigen::Index c = 0; c < logp.cols(); ++c) {
    const auto i = static_cast<std::size_t>(c);
    const float h = ColumnProbsAndEntropy(logp, c, p);
    for (Eigen::Index j = 0; j < logp.rows(); ++j) {
      // p_j = 0 gives 0 for the entropy term: the clamped l_j is finite.
      const float onehot = j == actions[i] ? 1.0f : 0.0f;
      dlogits(j, c) = c_logp[i] * (onehot - p[j]) - c_entropy[i] * p[j] * (std::max(logp(j, c), kMin) + h);
    }
  }
}

void EntropyAndProbs(const ConstMatrixRef& logp, std::span<float> entropy, MatrixRef probs) {
  assert(probs.rows() == logp.rows() && probs.cols() == logp.cols() && probs.innerStride() == 1);
  const Eigen::Index n = logp.rows(), cols = logp.cols();
  Eigen::Index c = 0;
#if defined(GRIDPPO_LANE_MATH)
  if (LanesFit(n, logp.outerStride()) && LanesFit(n, probs.outerStride())) {
    const __m512i in_offsets = ColumnOffsets(logp.outerStride()), out_offsets = ColumnOffsets(probs.outerStride());
    const __m512 lowest = _mm512_set1_ps(std::numeric_limits<float>::lowest());
    __m512 l[kMaxLaneActions], p[kMaxLaneActions];
    for (; c + kLanes <= cols; c += kLanes) {
      if (!GatherFinite(logp.col(c).data(), in_offsets, n, l)) {
        for (Eigen::Index k = c; k < c + kLanes; ++k) {
          entropy[static_cast<std::size_t>(k)] = ColumnProbsAndEntropy(logp, k, probs.col(k).data());
        }
        continue;
      }
      // Probs, then the entropy, as ColumnProbsAndEntropy, whose h = fma(-clamp(l), p, h) is this fnmadd.
      __m512 m = l[0];
      for (Eigen::Index j = 1; j < n; ++j) m = _mm512_max_ps(m, l[j]);
      __m512 sum = _mm512_setzero_ps();
      for (Eigen::Index j = 0; j < n; ++j) {
        p[j] = lanes::Exp(_mm512_sub_ps(l[j], m));
        sum = _mm512_add_ps(sum, p[j]);
      }
      for (Eigen::Index j = 0; j < n; ++j) p[j] = _mm512_div_ps(p[j], sum);
      __m512 h = _mm512_setzero_ps();
      for (Eigen::Index j = 0; j < n; ++j) h = _mm512_fnmadd_ps(_mm512_max_ps(l[j], lowest), p[j], h);
      Scatter(probs.col(c).data(), out_offsets, n, p);
      _mm512_storeu_ps(entropy.data() + c, h);
    }
  }
#endif
  for (; c < cols; ++c) entropy[static_cast<std::size_t>(c)] = ColumnProbsAndEntropy(logp, c, probs.col(c).data());
}

void ProbabilityRatio(std::span<const float> logp, std::span<const float> old_logp, std::span<float> ratio) {
  assert(old_logp.size() == logp.size() && ratio.size() == logp.size());
  std::size_t i = 0;
#if defined(GRIDPPO_LANE_MATH)
  for (; i + kLanes <= logp.size(); i += kLanes) {
    const __m512 d = _mm512_sub_ps(_mm512_loadu_ps(logp.data() + i), _mm512_loadu_ps(old_logp.data() + i));
    _mm512_storeu_ps(ratio.data() + i, lanes::Exp(d));
  }
#endif
  for (; i < logp.size(); ++i) ratio[i] = std::exp(logp[i] - old_logp[i]);
}

void CategoricalBackward(const ConstMatrixRef& logp, const ConstMatrixRef& probs, std::span<const float> entropy,
                         std::span<const std::int32_t> actions, std::span<const float> c_logp,
                         std::span<const float> c_entropy, MatrixRef dlogits) {
  constexpr float kMin = std::numeric_limits<float>::lowest();
  for (Eigen::Index c = 0; c < logp.cols(); ++c) {
    const auto i = static_cast<std::size_t>(c);
    const float h = entropy[i];
    for (Eigen::Index j = 0; j < logp.rows(); ++j) {
      const float onehot = j == actions[i] ? 1.0f : 0.0f;
      const float p = probs(j, c);
      dlogits(j, c) = c_logp[i] * (onehot - p) - c_entropy[i] * p * (std::max(logp(j, c), kMin) + h);
    }
  }
}

int Sample(const float* logits, int n, double u) {
  assert(n > 0 && u >= 0.0 && u < 1.0);
  float m = logits[0];
  for (int j = 1; j < n; ++j) m = std::max(m, logits[j]);
  double total = 0.0;
  for (int j = 0; j < n; ++j) total += std::exp(static_cast<double>(logits[j]) - m);
  const double target = u * total;  // compare unnormalized cumulative weights: no division per entry
  double cum = 0.0;
  int last_positive = 0;
  for (int j = 0; j < n; ++j) {
    const double w = std::exp(static_cast<double>(logits[j]) - m);
    if (w > 0.0) {
      last_positive = j;
      cum += w;
      if (target < cum) return j;
    }
  }
  return last_positive;
}

int Argmax(const float* logits, int n) {
  int best = 0;
  for (int j = 1; j < n; ++j) {
    if (logits[j] > logits[best]) best = j;
  }
  return best;
}

}  // namespace gridppo::nn
