// One training run end to end: config -> run directory -> learner updates (progress, progress.csv, periodic and best
// checkpoints) -> final checkpoint -> evaluation (clean + study protocols) -> eval.json, summary.md.
//
// The run directory:
//   config.toml                 the effective config
//   progress.csv                SB3 logger keys, one row per update
//   checkpoints/latest.safetensors, checkpoints/best.safetensors, checkpoints/update_NNNNNN.safetensors
//   eval.json, summary.md
// A stop request (SIGINT/SIGTERM) ends the run after the current update with a checkpoint; --resume continues it.
//
// Threading: RunTrainingSession may run on several threads at once (reproduce runs seeds concurrently); each call
// owns its learner and directory.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "ppo/config.h"
#include "ppo/evaluate.h"
#include "ppo/learner.h"

namespace gridppo::tools {

struct SessionOptions {
  std::string out_dir;      // created if missing; must be writable
  bool resume = false;      // continue from out_dir/checkpoints/latest.safetensors
  bool quiet = false;       // no progress bar
  int verbose = 0;          // 1: SB3's console table per update
  bool evaluate = true;     // final evaluation into eval.json
  std::string label = "train";
  // Called after every update (e.g. a shared progress display); may be empty.
  std::function<void(const ppo::Learner&)> on_update;
};

struct SessionResult {
  std::string out_dir;
  bool stopped = false;     // ended early by a stop request
  int64_t timesteps = 0;
  double train_seconds = 0;
  ppo::TimeSplit split;
  ppo::EvalResult clean, study;
};

SessionResult RunTrainingSession(const ppo::Config& cfg, const SessionOptions& options);

// The clean-protocol result's keys plus study_avg_reward from the study protocol and the whole study result under
// "study" (what `gridppo eval --json` prints and eval.json holds).
std::string EvalJson(const ppo::EvalResult& clean, const ppo::EvalResult& study);

// Evaluates a learner's current policy: clean (deterministic unless told otherwise) and study protocols.
void EvaluateBoth(const ppo::Learner& learner, const ppo::Config& cfg, int episodes, bool deterministic,
                  ppo::EvalResult& clean, ppo::EvalResult& study);

}  // namespace gridppo::tools
