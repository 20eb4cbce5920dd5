// The front-ends' face on a training run (the CLI's `train` and the Python binding's gridppo.train): a request (preset,
// file, overrides, or a run to resume) -> TrainTarget (config + run directory) -> ppo::RunTrainingSession (the
// library's run loop) with a progress bar, the signal handlers' stop flag (or-ed with the caller's), rollback
// notices on stderr, and learning_curve.png drawn from progress.csv at the end (also for a stopped run). Every
// session runs under its run directory's lock (tools/run_dir.h), which the caller claims first.
//
// Threading: may run on several threads at once (reproduce and ablate run sessions concurrently), one call per run
// directory.
#pragma once

#include <string>

#include "ppo/trainer.h"
#include "tools/config_options.h"
#include "tools/run_dir.h"

namespace gridppo::tools {

using ppo::EvalJson;
using ppo::EvaluateBoth;
using ppo::NonFinitePolicy;
using ppo::SessionOptions;
using ppo::SessionResult;

struct TrainTarget {
  ppo::Config config;
  std::string dir;
  bool resume = false;
  bool force = false;  // a new run may replace a non-empty directory (whole)
  int ranks = 1;       // data-parallel ranks the run trains on (what ClaimRunDir checks the config against)
};
// resume non-empty: that run directory with the config it was started with (its config.toml); a resumed run's
// config is fixed, so --preset, --config, --set, --seed and --out are refused with it, but --set
// run.total_timesteps=N (a new budget, at least the checkpoint's steps) and --threads (which does not change
// results). Else the config the options give, into `out` (default runs/<name>-<timestamp>). Throws
// std::invalid_argument for a refused combination or an empty path, std::runtime_error when there is nothing to
// resume.
TrainTarget ResolveTrainTarget(const ConfigOptions& config, const std::string& out, const std::string& resume,
                               bool force = false);

// Locks the target's run directory for the session; a new run's directory must be empty (or, with force, if it
// holds a run and nothing else, is replaced whole). Everything the session would refuse about the config
// (ppo::CheckTrainable: the memory budget, the split over the ranks) is refused first, before the directory is
// touched. Throws ppo::ConfigError, std::runtime_error: "run directory D is not empty ...", "... in use by pid N".
RunDirLock ClaimRunDir(const TrainTarget& target);

// `lock` is the run directory's (ClaimRunDir, or a sweep's own claim): the proof that no other writer is in it.
ppo::SessionResult RunTrainingSession(const ppo::Config& cfg, ppo::SessionOptions options, const std::string& label,
                                      bool quiet, const RunDirLock& lock);

}  // namespace gridppo::tools
