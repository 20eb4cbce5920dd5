// The front-ends' face on a training run (the CLI's `train` and the Python binding's gridppo.train): a request (preset,
// file, overrides, or a run to resume) -> TrainTarget (config + run directory) -> ppo::RunTrainingSession (the
// library's run loop) with a progress bar, the signal handlers' stop flag (or-ed with the caller's), rollback
// notices on stderr, and learning_curve.png drawn from progress.csv at the end (also for a stopped run).
//
// Threading: may run on several threads at once (reproduce and ablate run sessions concurrently), one call per run
// directory.
#pragma once

#include <string>

#include "ppo/trainer.h"
#include "tools/config_options.h"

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
};
// resume non-empty: that run directory with the config it was started with (its config.toml); else the config the
// options give, into `out` (default runs/<name>-<timestamp>). Throws std::runtime_error when there is nothing to
// resume.
TrainTarget ResolveTrainTarget(const ConfigOptions& config, const std::string& out, const std::string& resume);

ppo::SessionResult RunTrainingSession(const ppo::Config& cfg, ppo::SessionOptions options, const std::string& label,
                                      bool quiet);

}  // namespace gridppo::tools
