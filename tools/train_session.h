// The CLI's face on a training run: ppo::RunTrainingSession (the library's run loop) with a progress bar, the signal
// handlers' stop flag, rollback notices on stderr, and learning_curve.png drawn from progress.csv at the end (also
// for a stopped run).
//
// Threading: may run on several threads at once (reproduce and ablate run sessions concurrently), one call per run
// directory.
#pragma once

#include <string>

#include "ppo/trainer.h"

namespace gridppo::tools {

using ppo::EvalJson;
using ppo::EvaluateBoth;
using ppo::NonFinitePolicy;
using ppo::SessionOptions;
using ppo::SessionResult;

ppo::SessionResult RunTrainingSession(const ppo::Config& cfg, ppo::SessionOptions options, const std::string& label,
                                      bool quiet);

}  // namespace gridppo::tools
