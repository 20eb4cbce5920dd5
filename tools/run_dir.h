// A run directory as the unit of progress: which directories are runs (their marker), who may write one (an exclusive
// lock), what state it is in (new, started, resumable, complete) and how it is replaced whole (--force). train,
// reproduce and ablate (and the Python binding) all claim their run directories here; a sweep over many runs asks
// RunDirStatus which of them are left to do.
//
//   RUN/.gridppo-run  the marker: written when a session claims a new or empty directory, so that --force and every
//                     later claim can tell a run from a directory of the user's own (which is never written to)
//   RUN/.lock         flock(LOCK_EX) held for the whole session; holds the owner's pid for the refusal message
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

// An exclusive lock on a run directory, released on destruction. Only a missing directory, an empty one or a run
// (its marker, or a run from before the marker: config.toml beside checkpoints/) is claimed; anything else is
// refused before a byte is written (no .lock, no marker), so `--out /` or `--out ~` changes nothing. A claim that
// created the directory, the marker or the lock file takes them away again if the session wrote nothing of a run
// (a refused run leaves no directory behind).
class RunDirLock {
 public:
  RunDirLock() = default;
  // Throws std::runtime_error "run directory D is in use by pid N" when another writer holds it, and "D is not empty
  // and holds no gridppo run ..." for a directory that is no run.
  explicit RunDirLock(const std::string& dir);
  ~RunDirLock();
  RunDirLock(RunDirLock&& o) noexcept { *this = std::move(o); }
  RunDirLock& operator=(RunDirLock&& o) noexcept;
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;
  // Forgets what this claim created: the directory is no longer taken away on destruction (ReplaceRunDir moves the
  // directory aside under the lock, and the path then names the new one).
  void KeepDirectory() { created_dir_ = created_marker_ = created_lock_ = false; }

 private:
  void Release() noexcept;

  int fd_ = -1;
  std::string dir_;
  bool created_dir_ = false, created_marker_ = false, created_lock_ = false;
};

// True when the directory is missing or holds nothing of a run's: only its lock file and marker, or what a session
// creates before its config.toml (an empty checkpoints/, the write probe).
bool IsEmptyRunDir(const std::string& dir);
// True when the directory carries the run marker, or is a run from before the marker (config.toml and checkpoints/).
bool IsRunDir(const std::string& dir);

// Replaces a (locked) run directory whole with an empty one and returns the lock on the new one. Only a run is
// replaced, and only whole: a directory without the marker, or with anything in it that no session writes (a user's
// notes, a folder, a foreign file in checkpoints/), is refused naming the file, and nothing is changed. The old
// directory is renamed aside (".NAME.replaced-PID" beside it) and removed only once the new one exists and is locked:
// a kill at any point leaves either the old run whole at DIR, or an empty or new run at DIR and the old one whole
// aside (removed by the next --force), never a mix of the two.
RunDirLock ReplaceRunDir(const std::string& dir, RunDirLock old_lock);
// Throws std::runtime_error, changing nothing, when ReplaceRunDir would refuse `dir` (checked before a session
// starts, so that no other refusal can follow the replacement).
void CheckReplaceable(const std::string& dir);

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
