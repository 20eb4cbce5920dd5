// The learner's slab: n_steps x n_envs transitions in structure-of-arrays layout, written by the rollout's env
// blocks (each into its slice of every column) and read by the learner whole columns at a time.
//
//   Rollout blocks --(obs, action, log_prob, value, bonus, policy_version; the engine writes raw obs, reward,
//   flags and episode stats straight into their columns)--> slab --(GAE, minibatches)--> Learner
//
// The schema is ppo's: the engine's slot ring (engine/slot_ring.h) holds these slabs without knowing their columns.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gridppo::ppo {

struct SlabSchema {
  int n_steps = 0;
  int n_envs = 0;
  int obs_size = 0;
  size_t env_state_bytes = 0;  // room for the env's whole state after the slab's last step (0: none is kept)
};

// Per-transition columns are [n_steps][n_envs] (index Index(t, env)); obs columns are [n_steps][n_envs][obs_size].
// `last_*` describe the state after the slab's final step, which GAE needs to bootstrap. Whoever holds the slab may
// touch it; nobody else.
struct TrajectorySlab {
  // Throws std::invalid_argument naming the field unless n_steps, n_envs and obs_size are >= 1.
  explicit TrajectorySlab(const SlabSchema& schema);

  SlabSchema schema;

  std::vector<float> obs;               // policy input (normalized) the action was chosen from
  std::vector<uint8_t> raw_obs;         // the engine's obs, for running statistics
  std::vector<uint8_t> action;
  std::vector<float> log_prob;          // behaviour policy's log-prob of `action`
  std::vector<float> value;             // behaviour value estimate V(obs)
  std::vector<double> reward;           // raw environment reward
  std::vector<uint8_t> terminated;
  std::vector<uint8_t> truncated;
  std::vector<uint8_t> episode_start;   // obs is the first of an episode
  std::vector<float> bootstrap_value;   // V(terminal obs) where truncated and not terminated, else 0
  std::vector<float> bonus;             // unscaled exploration bonus of obs (0 when no bonus is computed)
  std::vector<uint32_t> policy_version; // version of the weights that chose `action`
  std::vector<double> episode_return;   // undiscounted return of the episode this step ended, else 0
  std::vector<int32_t> episode_length;  // length of the episode this step ended, else 0

  std::vector<float> last_obs;          // [n_envs][obs_size]
  std::vector<uint8_t> last_raw_obs;    // [n_envs][obs_size]
  std::vector<float> last_value;        // [n_envs] V(last_obs)
  std::vector<uint8_t> last_episode_start;  // [n_envs] the final step ended an episode
  // The env's state columns (engine::BatchedEnv::StateColumns, concatenated) after the final step, where the
  // writer keeps it: a consistent resume point that the learner can checkpoint while the actors run on.
  std::vector<std::byte> end_state;
  int64_t end_vector_steps = 0;         // vector steps taken when end_state was recorded

  size_t Index(int t, int env) const { return static_cast<size_t>(t) * schema.n_envs + env; }
  size_t transitions() const { return static_cast<size_t>(schema.n_steps) * schema.n_envs; }
};

}  // namespace gridppo::ppo
