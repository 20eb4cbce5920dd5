// Many training sessions at once: run specs -> a pool of `jobs` threads pulling the next spec -> results in spec
// order. reproduce and ablate both drive their runs through it so that both cores stay busy; each session is
// deterministic on its own, so results do not depend on the order in which the pool picks them up.
//
// Threading: RunSessions is called from the main thread; it starts and joins its own workers.
#pragma once

#include <string>
#include <vector>

#include "ppo/config.h"
#include "tools/train_session.h"

namespace gridppo::tools {

struct RunSpec {
  std::string label;    // shown in progress output, e.g. "phase1 seed 2"
  std::string out_dir;  // the session's run directory
  ppo::Config config;
};

// Throws the first session error (naming its label) after all workers have stopped; a stop signal ends the pool
// after the running sessions have checkpointed, and throws.
std::vector<SessionResult> RunSessions(const std::vector<RunSpec>& specs, int jobs, const std::string& title,
                                       bool quiet);

}  // namespace gridppo::tools
