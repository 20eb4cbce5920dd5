// Adam over one flat parameter vector: (params, grads, lr) -> params updated in place; state m, v, step.
// Semantics of torch 1.13 optim.Adam with foreach=False (_single_tensor_adam), weight_decay 0, amsgrad off:
//   step += 1
//   m = beta1 m + (1 - beta1) g          v = beta2 v + (1 - beta2) g^2            (float32)
//   bc1 = 1 - beta1^step, bc2 = 1 - beta2^step                                   (double, like Python floats)
//   p -= (lr / bc1) * m / (sqrt(v) / sqrt(bc2) + eps)    -- eps AFTER the bias correction of sqrt(v)
// Threading: one thread (the learner) owns an Adam.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace gridppo::nn {

struct AdamOptions {
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-5;  // SB3's value (torch's default is 1e-8)
};

class Adam {
 public:
  Adam(std::size_t num_params, AdamOptions options = {});

  // lr is passed per step so schedules live with the caller.
  void Step(std::span<float> params, std::span<const float> grads, double lr);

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
