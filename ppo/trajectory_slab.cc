// TrajectorySlab: every column sized once from the schema, so writers never allocate.
#include "ppo/trajectory_slab.h"

#include <stdexcept>
#include <string>

namespace gridppo::ppo {

namespace {
void RequirePositive(const char* field, int value) {
  if (value < 1) {
    throw std::invalid_argument(std::string("trajectory slab ") + field + " must be >= 1 (got " +
                                std::to_string(value) + ")");
  }
}
}  // namespace

TrajectorySlab::TrajectorySlab(const SlabSchema& s) : schema(s) {
  RequirePositive("n_steps", s.n_steps);
  RequirePositive("n_envs", s.n_envs);
  RequirePositive("obs_size", s.obs_size);
  const size_t n = static_cast<size_t>(s.n_steps) * s.n_envs;
  const size_t obs_n = n * s.obs_size;
  const size_t last_n = static_cast<size_t>(s.n_envs) * s.obs_size;
  obs.resize(obs_n);
  raw_obs.resize(obs_n);
  action.resize(n);
  log_prob.resize(n);
  value.resize(n);
  reward.resize(n);
  terminated.resize(n);
  truncated.resize(n);
  episode_start.resize(n);
  bootstrap_value.resize(n);
  bonus.resize(n);
  policy_version.resize(n);
  episode_return.resize(n);
  episode_length.resize(n);
  last_obs.resize(last_n);
  last_raw_obs.resize(last_n);
  last_value.resize(s.n_envs);
  last_episode_start.resize(s.n_envs);
  end_state.resize(s.env_state_bytes);
}

}  // namespace gridppo::ppo
