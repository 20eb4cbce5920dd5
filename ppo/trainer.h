// The run loop: config -> run directory -> learner updates (progress.csv, periodic and best checkpoints, non-finite
// guards and rollback) -> final checkpoint -> evaluation (clean + study protocols) -> eval.json, summary.md.
//
// The run directory:
//   config.toml                 the effective config
//   progress.csv                SB3 logger keys, one row per update
//   checkpoints/latest.safetensors, checkpoints/best.safetensors, checkpoints/update_NNNNNN.safetensors
//   eval.json, summary.md
//   rollbacks.log               one line per --on-nonfinite=rollback recovery (only when one happened)
// A stop request (SIGINT/SIGTERM) ends the run after the current update with a checkpoint (also one that arrives
// during the quick evaluation before a checkpoint, or the final evaluation: both poll it every step, and the
// checkpoints are written before the process ends); --resume continues it
// from checkpoints/latest.safetensors and cuts progress.csv back to that checkpoint's update, so the rows of updates
// it redoes are not duplicated. A resume first checks that the checkpoint is this run's (its run identity is
// config.toml's, ppo/checkpoint.h) and that progress.csv holds this run's rows in order up to it
// (ppo/progress_csv.h); it refuses anything else, changing nothing. The training time (summary.md, SessionResult)
// is cumulative over every session of the run: the checkpoint carries it.
//
// Failure handling: every checkpoint is written before latest.safetensors is replaced, so a kill, a full disk or a
// non-finite update never costs more than the work since the last checkpoint. A write error throws
// CheckpointWriteError; a non-finite loss, gradient or parameter throws NonFiniteError (or, with
// NonFinitePolicy::kRollback, reloads the last checkpoint and continues at half the learning rate).
//
// Front-ends (the CLI, the Python binding) attach through SessionOptions: on_update for progress display,
// stop_requested for signals. Tests reach the guards through after_update_for_test, which no front-end sets: a
// Release user cannot trip it from the environment or the command line.
//
// Every file the session writes whole goes through nn::WriteFileAtomically (unique temp file, fsync, rename, fsync of
// the directory); learning_curve.png is the front-end's (it is a picture).
//
// Data-parallel (SessionOptions::comm with R > 1 ranks): every rank calls RunTrainingSession with the same config
// and options. Rank 0 owns the run directory: it alone reads and writes config.toml, progress.csv, the checkpoints
// (gathered from every rank, ppo/checkpoint.h), eval.json and summary.md, and it alone evaluates; its decisions
// (a better checkpoint, a stop during evaluation, a rollback) reach the other ranks, and so do its errors. A stop
// request on any rank stops every rank after the same update. Every check_every updates the ranks compare a hash
// of their parameters and Adam state, and a difference throws DivergenceError on every rank.
//
// Threading: RunTrainingSession may run on several threads at once (reproduce runs seeds concurrently); each call
// owns its learner and directory. The callbacks run on the calling thread.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include "ppo/checkpoint.h"
#include "ppo/communicator.h"
#include "ppo/config.h"
#include "ppo/evaluate.h"
#include "ppo/learner.h"

namespace gridppo::ppo {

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

// Data-parallel ranks whose parameters differ: the reduction lost its fixed order, or a rank computed something
// else. The message names the update and every rank's hash.
class DivergenceError : public std::runtime_error {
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
  int verbose = 0;          // 1: SB3's console table per update
  bool evaluate = true;     // final evaluation into eval.json
  NonFinitePolicy on_nonfinite = NonFinitePolicy::kStop;
  int max_rollbacks = 3;    // per run directory, counted across resumes (rollbacks.log)
  // Data-parallel ranks (nullptr or one rank: a single process); outlives the session.
  Communicator* comm = nullptr;
  int check_every = 10;     // data-parallel: updates between parameter-hash comparisons (0: never)
  // Called after every update, once its checkpoints are written (e.g. a progress display); may be empty.
  std::function<void(const Learner&)> on_update;
  // Polled after every update, before its checkpoints and again after on_update: true ends the run after that
  // update, with a checkpoint (SIGINT/SIGTERM, a Python callback returning False); may be empty.
  std::function<bool()> stop_requested;
  // Called with the rollbacks.log line of each --on-nonfinite=rollback recovery; may be empty.
  std::function<void(const std::string&)> on_rollback;
  // Test seam: called right after each update, before the non-finite guards (a test poisons a weight here).
  std::function<void(Learner&)> after_update_for_test;
};

struct SessionResult {
  std::string out_dir;
  bool stopped = false;     // ended early by a stop request
  int64_t timesteps = 0;
  double train_seconds = 0;  // wall-clock, over every session of the run (a resume continues the checkpoint's)
  TimeSplit split;
  AllreduceStats allreduce;  // data-parallel only: this rank's minibatch collectives in this session
  EvalResult clean, study;
};

SessionResult RunTrainingSession(const Config& cfg, const SessionOptions& options);

// The checkpoint a resume of run directory `dir` continues from: checkpoints/latest.safetensors, or, when a kill or a
// full disk came before the first latest was written, the newest whole checkpoint there is (update_NNNNNN by its
// number, or best when it is newer by its update). Empty when the run has no checkpoint at all.
std::string ResumeCheckpoint(const std::string& dir);

// A whole run-directory file (eval.json, summary.md, ...) written atomically; throws CheckpointWriteError.
void WriteRunFile(const std::string& path, const std::string& text);

// Who wrote an eval.json, of which checkpoint: a sweep takes only its own run's final evaluation as the run's result
// (an `eval --episodes 1 --stochastic` of the same run writes one too).
struct EvalProvenance {
  const char* written_by;  // "train": the run's own final evaluation; "eval": `gridppo eval` or gridppo.evaluate
  RunIdentity identity;    // the checkpoint's run
  std::int64_t timesteps = 0;  // the checkpoint's
};
// eval.json's "provenance" object as JSON text: EvalJson writes it, and a reader that asks whether an eval.json is
// a given run's compares with it.
std::string ProvenanceJson(const EvalProvenance& from);
// The clean-protocol result's keys plus study_avg_reward from the study protocol, the whole study result under
// "study" and who wrote it under "provenance" (what `gridppo eval --json` prints and eval.json holds).
std::string EvalJson(const EvalResult& clean, const EvalResult& study, const EvalProvenance& from);

// Evaluates a learner's current policy: clean (deterministic unless told otherwise) and study protocols. False when
// `stop` (polled every vector step; may be empty) ended it early: the results are then incomplete.
bool EvaluateBoth(const nn::ActorCritic& net, const VecNormalize& vecnorm, const Config& cfg, int episodes,
                  bool deterministic, EvalResult& clean, EvalResult& study,
                  const std::function<bool()>& stop = {});

}  // namespace gridppo::ppo
