// GAE: envs in blocks of kBlock columns, steps backwards; the float64 accumulators live on the stack.
// Bit-exactness with numpy needs every product rounded before it is added: no fused multiply-add contraction.
#pragma GCC push_options  // popped at the end, so the pragma ends with this file in a unity build too
#pragma GCC optimize("fp-contract=off")

#include "ppo/gae.h"

#include <algorithm>
#include <cassert>

namespace gridppo::ppo {

void ComputeGae(int T, int N, const float* rewards, const float* values, const std::uint8_t* episode_starts,
                const float* last_values, const std::uint8_t* last_dones, double gamma, double gae_lambda,
                float* advantages_out, float* returns_out) {
  assert(T >= 1 && N >= 1);
  constexpr int kBlock = 64;
  const float gamma32 = static_cast<float>(gamma);
  const float gamma_lambda32 = static_cast<float>(gamma * gae_lambda);  // Python float product, then numpy's cast
  for (int e0 = 0; e0 < N; e0 += kBlock) {
    const int e1 = std::min(N, e0 + kBlock);
    double gae[kBlock];
    // Last step: 1.0 - dones is a float64 array, which promotes delta and the accumulator to float64.
    {
      const int t = T - 1;
      for (int e = e0; e < e1; ++e) {
        const size_t i = static_cast<size_t>(t) * N + e;
        const double nnt = last_dones[e] ? 0.0 : 1.0;
        const float gv = gamma32 * last_values[e];
        const double delta = static_cast<double>(rewards[i]) + static_cast<double>(gv) * nnt -
                             static_cast<double>(values[i]);
        gae[e - e0] = delta;  // + gamma * lambda * nnt * 0
        advantages_out[i] = static_cast<float>(gae[e - e0]);
      }
    }
    for (int t = T - 2; t >= 0; --t) {
      for (int e = e0; e < e1; ++e) {
        const size_t i = static_cast<size_t>(t) * N + e;
        const size_t next = i + static_cast<size_t>(N);
        const float nnt = 1.0f - (episode_starts[next] ? 1.0f : 0.0f);
        const float gv = (gamma32 * values[next]) * nnt;
        const float delta = (rewards[i] + gv) - values[i];
        const float decay = gamma_lambda32 * nnt;
        gae[e - e0] = static_cast<double>(delta) + static_cast<double>(decay) * gae[e - e0];
        advantages_out[i] = static_cast<float>(gae[e - e0]);
      }
    }
  }
  const size_t n = static_cast<size_t>(T) * N;
  for (size_t i = 0; i < n; ++i) returns_out[i] = advantages_out[i] + values[i];
}

float BootstrapTimeout(float reward, float terminal_value, double gamma) {
  const float discounted = static_cast<float>(gamma) * terminal_value;
  return reward + discounted;
}

}  // namespace gridppo::ppo

#pragma GCC pop_options
