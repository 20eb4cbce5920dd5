// Generalized advantage estimation over a rollout: rewards, values, episode starts [step][env] -> advantages and
// returns [step][env], reproducing SB3 2.3.2's RolloutBuffer.compute_returns_and_advantage bit for bit.
//
// SB3's dtypes (numpy value-based casting), which this code follows on purpose:
//   last step:  next_non_terminal = 1.0 - dones is float64, so delta and the accumulator are float64 there;
//   other steps: delta = f32(f32(r + f32(f32(f32(gamma) * v_next) * nnt)) - v), while the accumulator stays float64:
//                gae = f64(delta) + f64(f32(f32(gamma * lambda) * nnt)) * gae;
//   advantages = f32(gae); returns = f32(advantages + values).
// episode_starts[t][e] = 1 means the transition at t - 1 ended an episode (SB3's _last_episode_starts); a timeout
// is still terminal here, its bootstrap lives in the reward (BootstrapTimeout).
//
// Threading: pure function; distinct calls may run concurrently.
#pragma once

#include <cstdint>

namespace gridppo::ppo {

// rewards, values, advantages_out, returns_out: [T][N] float32; episode_starts [T][N] 0/1; last_values [N] = V of
// the obs after the last step; last_dones [N] = done flags of the last step. No allocation.
void ComputeGae(int T, int N, const float* rewards, const float* values, const std::uint8_t* episode_starts,
                const float* last_values, const std::uint8_t* last_dones, double gamma, double gae_lambda,
                float* advantages_out, float* returns_out);

// SB3's timeout fix, rewards[idx] += gamma * V(terminal_obs), as numpy evaluates it on the float32 reward buffer:
// f32(f32(r) + f32(f32(gamma) * v)). Apply it only to truncated-and-not-terminated steps.
// Out of line so that callers' FMA contraction cannot fuse the two roundings.
float BootstrapTimeout(float reward, float terminal_value, double gamma);

}  // namespace gridppo::ppo
