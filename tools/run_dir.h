// A run directory as the unit of progress: who may write it (an exclusive lock), what state it is in (new, started,
// resumable, complete) and how it is replaced whole (--force). train, reproduce and ablate (and the Python binding)
// all claim their run directories here; a sweep over many runs asks RunDirStatus which of them are left to do.
//
//   RUN/.lock    flock(LOCK_EX) held for the whole session; holds the owner's pid for the refusal message
//
// Threading: any thread; each RunDirLock is owned by one session. Two locks on one directory conflict even within
// one process (flock locks belong to the open file), so two sessions of one reproduce cannot share a directory.
#pragma once

#include <optional>
#include <string>

#include "ppo/checkpoint.h"
#include "ppo/config.h"
#include "ppo/evaluate.h"

namespace gridppo::tools {

// An exclusive lock on a run directory (created if missing), released on destruction.
class RunDirLock {
 public:
  RunDirLock() = default;
  // Throws std::runtime_error "run directory D is in use by pid N" when another writer holds it.
  explicit RunDirLock(const std::string& dir);
  ~RunDirLock();
  RunDirLock(RunDirLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  RunDirLock& operator=(RunDirLock&& o) noexcept;
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;

 private:
  int fd_ = -1;
};

// True when the directory is missing or holds nothing of a run's: only its lock file, or what a session creates
// before its config.toml (an empty checkpoints/, the write probe).
bool IsEmptyRunDir(const std::string& dir);

// Replaces a (locked) run directory whole with an empty one and returns the lock on the new one. The old directory
// is renamed aside (".NAME.replaced-PID" beside it) and removed only once the new one exists and is locked: a kill
// at any point leaves either the old run whole at DIR, or an empty or new run at DIR and the old one whole aside
// (removed by the next --force), never a mix of the two.
RunDirLock ReplaceRunDir(const std::string& dir, RunDirLock old_lock);

enum class RunState {
  kNew,        // missing or empty
  kStarted,    // this run's config.toml (and maybe some progress.csv rows) but no checkpoint yet: nothing to resume
  kResumable,  // this run's latest checkpoint, not yet finished and evaluated
  kComplete,   // the final checkpoint (update == the run's last) and a well-formed eval.json
};
struct RunStatus {
  RunState state = RunState::kNew;
  std::optional<ppo::CheckpointProgress> checkpoint;  // kResumable, kComplete
  ppo::EvalResult clean, study;                       // kComplete: from eval.json
};
// What is in `dir` for a run of `cfg`. Throws std::runtime_error when the directory holds something else (another
// run's config.toml or checkpoint, a non-empty directory that is no run), naming the directory and both identities.
RunStatus RunDirStatus(const std::string& dir, const ppo::Config& cfg);

}  // namespace gridppo::tools
