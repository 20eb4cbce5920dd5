// Learning-rate and bonus schedules.
// Bit-exactness with numpy needs every product rounded before it is added: no fused multiply-add contraction.
#pragma GCC push_options  // popped at the end, so the pragma ends with this file in a unity build too
#pragma GCC optimize("fp-contract=off")

#include "ppo/schedule.h"

#include <algorithm>
#include <cassert>

namespace gridppo::ppo {

double ProgressRemaining(std::int64_t num_timesteps, std::int64_t total_timesteps) {
  assert(total_timesteps > 0);
  return 1.0 - static_cast<double>(num_timesteps) / static_cast<double>(total_timesteps);
}

double UpdateProgressRemaining(const Config& cfg, std::int64_t update) {
  const std::int64_t per_update = UpdateSize(cfg);
  std::int64_t total = cfg.run.total_timesteps;
  if (cfg.run.loop == RunLoop::kStudy) {
    const std::int64_t rounds = cfg.run.study_rounds;
    total = (update / rounds + 1) * rounds * per_update;
  }
  return ProgressRemaining((update + 1) * per_update, total);
}

double LearningRate(LrSchedule schedule, double lr0, double floor, double progress_remaining) {
  switch (schedule) {
    case LrSchedule::kConstant: return lr0;
    case LrSchedule::kLinear: return lr0 * std::max(progress_remaining, 0.0);
    case LrSchedule::kStudy: return std::max(lr0 * (0.5 + 0.5 * progress_remaining), floor);
  }
  assert(false);
  return lr0;
}

double LearningRate(const PpoSection& ppo, double progress_remaining) {
  return LearningRate(ppo.lr_schedule, ppo.lr, ppo.lr_floor, progress_remaining);
}

double BonusBeta(double beta0, std::int64_t update, std::int64_t num_updates) {
  assert(num_updates >= 1 && update >= 0 && update < num_updates);
  return beta0 * (1.0 - static_cast<double>(update) / static_cast<double>(num_updates));
}

}  // namespace gridppo::ppo

#pragma GCC pop_options
