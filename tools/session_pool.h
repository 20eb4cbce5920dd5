// Many training sessions at once: run specs -> a pool of `jobs` threads pulling the next spec -> results in spec
// order. reproduce and ablate both drive their runs through it so that both cores stay busy; each session is
// deterministic on its own, so results do not depend on the order in which the pool picks them up.
//
// The run directories are the sweep's progress (tools/run_dir.h): each spec's directory is locked, then a complete
// run is read back from its eval.json and final checkpoint without training, a resumable one is resumed, one that
// was started but never checkpointed is started again, and a new one is trained. So running the same sweep again
// after an interruption does only what is left.
//
// Cores: the pool runs min(jobs, runs) sessions at once, each in a worker arena (engine/parallel_for.h) of
// SessionThreads of them, so two sessions on two cores keep one thread each rather than four threads fighting for
// two cores; a session gets more only when cores would otherwise be idle (jobs or runs fewer than cores). Results
// do not depend on it (a run's results do not depend on its thread count).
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

struct SweepResult {
  std::vector<SessionResult> results;  // in spec order; only meaningful when !stopped
  int skipped = 0;                     // complete on disk already: read back, not trained
  int resumed = 0;                     // continued from their latest checkpoint
  int complete = 0;                    // complete at the end (skipped ones included)
  bool stopped = false;                // a stop signal ended the sweep; the running sessions checkpointed
};

// Threads per session when `sessions` run at once: AllowedParallelism() / sessions, at least 1.
int SessionThreads(int sessions);

// Throws std::invalid_argument when two specs share a run directory, and the first session error (naming its
// label) after all workers have stopped.
SweepResult RunSessions(const std::vector<RunSpec>& specs, int jobs, const std::string& title, bool quiet);

// For a stopped sweep: says on stderr how far it got and how to continue it (the same command again), and returns
// the exit code for the stop signal (130/143).
int ReportStoppedSweep(const SweepResult& sweep, size_t runs, const std::string& command, const std::string& out);

}  // namespace gridppo::tools
