// Adam over one flat parameter vector: (params, grads, lr) -> params updated in place; state m, v, step.
// Semantics of torch 1.13 optim.Adam with foreach=False (_single_tensor_adam), weight_decay 0, amsgrad off:
//   step += 1
//   m = beta1 m + (1 - beta1) g          v = beta2 v + (1 - beta2) g^2            (float32)
//   bc1 = 1 - beta1^step, bc2 = 1 - beta2^step                                   (double, like Python floats)
//   p -= (lr / bc1) * m / (sqrt(v) / sqrt(bc2) + eps)    -- eps AFTER the bias correction of sqrt(v)
// Threading: one thread (the learner) owns an Adam. The exception is StepRange: between one BeginStep and the next,
// any number of threads may call it on disjoint ranges.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "nn/fixed_divisor.h"

namespace gridppo::nn {

struct AdamOptions {
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-5;  // SB3's value (torch's default is 1e-8)
};

// One step's scalars, every one rounded to float once (torch's tensor-scalar ops run in the tensor's dtype).
// sqrt(bc2) divides by a multiply in double: the divider's time was a third of the step's, and the bits are the
// division's (fixed_divisor.h).
struct AdamStepScalars {
  float b1, one_minus_b1, b2, one_minus_b2;
  FixedDivisor bc2_sqrt;
  float eps, neg_step_size;
};

class Adam {
 public:
  Adam(std::size_t num_params, AdamOptions options = {});

  // lr is passed per step so schedules live with the caller.
  void Step(std::span<float> params, std::span<const float> grads, double lr);
  // Step in pieces, for a caller that splits it over threads by parameter range: BeginStep advances the step count
  // and gives the step's scalars, StepRange updates [begin, end). The update is element by element, so any split
  // gives Step's bits. grad_scale multiplies each gradient as it is read (a clip coefficient, float32 like torch's
  // in-place mul_), so the same bits come out as from scaling the vector first, without writing it back.
  AdamStepScalars BeginStep(double lr);
  void StepRange(const AdamStepScalars& k, std::span<float> params, std::span<const float> grads, std::size_t begin,
                 std::size_t end, float grad_scale = 1.0f);

  const AdamOptions& options() const { return options_; }
  std::int64_t step() const { return step_; }
  std::span<const float> exp_avg() const { return m_; }
  std::span<const float> exp_avg_sq() const { return v_; }
  // Checkpoint restore. Throws std::invalid_argument if sizes differ from num_params or step < 0.
  void SetState(std::int64_t step, std::span<const float> exp_avg, std::span<const float> exp_avg_sq);

 private:
  AdamOptions options_;
  std::int64_t step_ = 0;
  std::vector<float> m_, v_;
};

}  // namespace gridppo::nn
