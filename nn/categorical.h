// Categorical action head: logits [A x B] -> log-probs -> log_prob(actions), entropy, samples; and the backward of
// a per-sample loss c_lp * log_prob + c_ent * entropy to dlogits. Matches torch.distributions.Categorical:
//   logp = z - logsumexp(z) (max-shifted, so +-1e30 or -inf entries are fine as long as one entry is finite)
//   entropy = -sum_j clamp(logp_j, min = float_min) * p_j   (the clamp keeps 0 * -inf out of the sum)
// With AVX-512 the training path's functions (LogSoftmax, EntropyAndProbs, ProbabilityRatio) run 16 columns at a
// time, each lane following its column's scalar steps with glibc's expf and logf bits (lane_math.h), for heads of
// up to 32 actions (wider ones take the scalar loop): a column's numbers do not depend on the columns around it.
// Stateless free functions; safe from any thread.
#pragma once
#include <cstdint>
#include <span>

#include "nn/types.h"

namespace gridppo::nn {

// logp [A x B] = log-softmax of each column of logits (logp may alias logits).
void LogSoftmax(const ConstMatrixRef& logits, MatrixRef logp);

// out[i] = logp(actions[i], i).
void LogProb(const ConstMatrixRef& logp, std::span<const std::int32_t> actions, std::span<float> out);

// out[i] = -sum_j clamp(logp_ji, float_min) * exp(logp_ji).
void Entropy(const ConstMatrixRef& logp, std::span<float> out);

// Backward of L = sum_i (c_lp[i] * logp(a_i, i) + c_ent[i] * H_i) with p = softmax(z), l = logp:
//   dlogp_a/dz_j = [j == a] - p_j
//   dH/dz_j      = -p_j * (l_j + H)        (from H = -sum_k p_k l_k, dp_k/dz_j = p_k([k == j] - p_j))
// so dL/dz_j = c_lp * ([j == a] - p_j) - c_ent * p_j * (clamp(l_j) + H). Overwrites dlogits [A x B].
void CategoricalBackward(const ConstMatrixRef& logp, std::span<const std::int32_t> actions,
                         std::span<const float> c_logp, std::span<const float> c_entropy, MatrixRef dlogits);

// The training path's fused pair (the same numbers as Entropy + CategoricalBackward, one exp per entry instead of
// two): EntropyAndProbs also keeps torch's probabilities p [A x B], which CategoricalBackward then reuses.
void EntropyAndProbs(const ConstMatrixRef& logp, std::span<float> entropy, MatrixRef probs);
void CategoricalBackward(const ConstMatrixRef& logp, const ConstMatrixRef& probs, std::span<const float> entropy,
                         std::span<const std::int32_t> actions, std::span<const float> c_logp,
                         std::span<const float> c_entropy, MatrixRef dlogits);

// PPO's probability ratio: ratio[i] = exp(logp[i] - old_logp[i]), with std::exp's bits.
void ProbabilityRatio(std::span<const float> logp, std::span<const float> old_logp, std::span<float> ratio);

// Inverse-CDF sample from one column of logits: the smallest a with u < sum_{j<=a} p_j, u in [0, 1) supplied by
// the caller from a counter-based stream (so the result does not depend on which thread runs it). Entries with
// p_j = 0 are never chosen; rounding at the top of the CDF falls back to the last entry with p_j > 0.
int Sample(const float* logits, int n, double u);

// Index of the largest logit (first one on ties, like torch.argmax).
int Argmax(const float* logits, int n);

}  // namespace gridppo::nn
