// Schedules: progress (1 -> 0 over the run) or update index -> learning rate, exploration-bonus weight.
// Threading: pure functions.
#pragma once

#include <cstdint>

#include "ppo/config.h"

namespace gridppo::ppo {

// SB3's progress_remaining = 1 - num_timesteps / total_timesteps, evaluated at each update after its rollouts.
// It dips slightly below 0 on the last update, because SB3 rounds the run up to whole rollouts.
double ProgressRemaining(std::int64_t num_timesteps, std::int64_t total_timesteps);
// progress_remaining of update u (0-based), after its rollouts. With run.loop = "study" it restarts with every learn()
// call, because each call sets _total_timesteps = num_timesteps + n_steps * study_rounds: phase 4's rate then stays
// in [1.25e-4, 1.875e-4].
double UpdateProgressRemaining(const Config& cfg, std::int64_t update);

// constant: lr0. linear: lr0 * p (SB3's get_linear_fn from lr0 to 0), with p clamped at 0 so that the rounded-up
// last update cannot get a negative rate. study: max(lr0 * (0.5 + 0.5 * p), floor), the study's own lambda, p as is.
double LearningRate(LrSchedule schedule, double lr0, double floor, double progress_remaining);
double LearningRate(const PpoSection& ppo, double progress_remaining);

// OPPO+'s annealed bonus weight beta_u = beta0 * (1 - u / U) for update u in [0, U): beta0 at u = 0, beta0 / U at
// the last update.
double BonusBeta(double beta0, std::int64_t update, std::int64_t num_updates);

}  // namespace gridppo::ppo
