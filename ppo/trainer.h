// One training run end to end: config -> run directory -> learner updates (progress, progress.csv, periodic and best
// checkpoints) -> final checkpoint -> evaluation (clean + study protocols) -> eval.json, summary.md.
//
// The run directory:
//   config.toml                 the effective config
//   progress.csv                SB3 logger keys, one row per update
//   checkpoints/latest.safetensors, checkpoints/best.safetensors, checkpoints/update_NNNNNN.safetensors
//   eval.json, summary.md
//   rollbacks.log               one line per --on-nonfinite=rollback recovery (only when one happened)
// A stop request (SIGINT/SIGTERM) ends the run after the current update with a checkpoint; --resume continues it
// from checkpoints/latest.safetensors and cuts progress.csv back to that checkpoint's update, so the rows of updates
// it redoes are not duplicated.
//
// Failure handling: every checkpoint is written before latest.safetensors is replaced, so a kill, a full disk or a
// non-finite update never costs more than the work since the last checkpoint. A write error throws
// CheckpointWriteError; a non-finite loss, gradient or parameter throws NonFiniteError (or, with
// NonFinitePolicy::kRollback, reloads the last checkpoint and continues at half the learning rate).
//
// Test hook (not a user setting): GRIDPPO_TEST_INJECT_NAN_AT_UPDATE=N makes the session write a NaN into the first
// policy parameter right after update N, once per process, so the guards can be tested on a healthy config.
//
// Threading: RunTrainingSession may run on several threads at once (reproduce runs seeds concurrently); each call
// owns its learner and directory.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include "ppo/config.h"
#include "ppo/evaluate.h"
#include "ppo/learner.h"

namespace gridppo::tools {

// A non-finite loss, gradient or parameter; the message names the update and the quantity.
class NonFiniteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A checkpoint (or another run file) could not be written, e.g. a full disk; the previous checkpoint is intact.
class CheckpointWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class NonFinitePolicy {
  kStop,      // throw NonFiniteError; the last checkpoint stays as it was
  kRollback,  // reload the last checkpoint, halve ppo.lr (and ppo.lr_floor), continue; at most max_rollbacks times
};

struct SessionOptions {
  std::string out_dir;      // created if missing; must be writable
  bool resume = false;      // continue from out_dir/checkpoints/latest.safetensors
  bool quiet = false;       // no progress bar
  int verbose = 0;          // 1: SB3's console table per update
  bool evaluate = true;     // final evaluation into eval.json
  std::string label = "train";
  NonFinitePolicy on_nonfinite = NonFinitePolicy::kStop;
  int max_rollbacks = 3;    // per run directory, counted across resumes (rollbacks.log)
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
