// Many training sessions at once: run specs -> a pool of `jobs` threads pulling the next spec, longest
// (run.total_timesteps) first -> results in spec order. reproduce and ablate both drive their runs through it so that both cores stay busy; each session is
// deterministic on its own, so results do not depend on the order in which the pool picks them up.
//
// The run directories are the sweep's progress (tools/run_dir.h): each spec's directory is locked, then a complete
// run is read back from its eval.json and final checkpoint without training, a resumable one is resumed, one that
// was started but never checkpointed is started again, and a new one is trained. So running the same sweep again
// after an interruption does only what is left.
//
// Across MPI ranks (ppo/communicator.h), each rank trains its share of the specs (RankShares) with its own `jobs`
// threads, then every rank waits for the others. Rank 0 learns the other ranks' results from their run directories,
// exactly as it reads back a run completed by an earlier sweep, so no result crosses MPI and a run's result is the
// same bits whichever rank, thread or sweep trained it. A rank that dies or hangs must not hold the others forever:
// the wait gives up after `rank_timeout` seconds in which no unfinished run directory changed, lists the missing runs
// and ends the job (the same command again trains only those). Under mpirun a dead rank makes mpirun end the whole
// job within a second (SIGTERM, then SIGKILL); then the run directories alone carry the progress, and the re-run
// resumes each interrupted run from its latest checkpoint.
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

#include "ppo/communicator.h"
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
  bool root = true;                    // this process writes the sweep's outputs (rank 0); results are only its
  std::vector<size_t> missing;         // when stopped: the specs not complete (on rank 0, over every rank's share)
};

// Which rank trains each spec: longest first (total_timesteps), each to the rank with the least work so far, ties
// to the lower rank. A function of the specs and the rank count alone, so every rank computes the same shares.
std::vector<int> RankShares(const std::vector<RunSpec>& specs, int ranks);
//
// Threads per session when `sessions` run at once: AllowedParallelism() / sessions, at least 1.
int SessionThreads(int sessions);

// Throws std::invalid_argument when two specs share a run directory, and the first session error (naming its
// label) after all workers have stopped.
// Collective over `comm` (every rank passes the same specs). rank_timeout: seconds without progress on disk after
// which a waiting rank gives up on the others (see above).
SweepResult RunSessions(const std::vector<RunSpec>& specs, int jobs, const std::string& title, bool quiet,
                        ppo::Communicator& comm = ppo::WorldCommunicator(), double rank_timeout = 600);

// For a stopped sweep: says on stderr (rank 0 only) how far it got, which runs are missing and how to continue it
// (the same command again), and returns the exit code for the stop signal (130/143; 2 when another rank stopped).
int ReportStoppedSweep(const SweepResult& sweep, const std::vector<RunSpec>& specs, const std::string& command,
                       const std::string& out);

}  // namespace gridppo::tools
