// Categorical action head; see categorical.h.
#include "nn/categorical.h"

#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

namespace gridppo::nn {

void LogSoftmax(const ConstMatrixRef& logits, MatrixRef logp) {
  const Eigen::Index n = logits.rows();
  for (Eigen::Index c = 0; c < logits.cols(); ++c) {
    const float m = logits.col(c).maxCoeff();
    // torch.logsumexp: max + log(sum(exp(z - max))); an infinite max is not subtracted (would give nan).
    const float shift = std::isinf(m) ? 0.0f : m;
    float sum = 0.0f;
    for (Eigen::Index j = 0; j < n; ++j) sum += std::exp(logits(j, c) - shift);
    const float lse = std::log(sum) + shift;
    for (Eigen::Index j = 0; j < n; ++j) logp(j, c) = logits(j, c) - lse;
  }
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
  for (Eigen::Index j = 0; j < logp.rows(); ++j) h -= std::max(logp(j, c), kMin) * p[j];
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
  for (Eigen::Index c = 0; c < logp.cols(); ++c) {
    entropy[static_cast<std::size_t>(c)] = ColumnProbsAndEntropy(logp, c, probs.col(c).data());
  }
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
