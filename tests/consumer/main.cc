// The installed library from another project: a preset -> one PPO update -> "consumer ok <timesteps>".
#include <cstdio>

#include "ppo/config.h"
#include "ppo/learner.h"

int main() {
  const gridppo::ppo::Config cfg =
      gridppo::ppo::LoadConfig("phase1", std::nullopt, {"ppo.n_steps=64", "run.total_timesteps=64"});
  gridppo::ppo::Learner learner(cfg);
  learner.RunUpdate();
  std::printf("consumer ok %lld\n", static_cast<long long>(learner.num_timesteps()));
  return learner.Done() && learner.num_timesteps() == 64 ? 0 : 1;
}
