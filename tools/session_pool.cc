// A work queue of training sessions over a few std::threads, each session in a worker arena of its share of the
// cores, on each rank; then the ranks' barrier and rank 0's read-back of the other ranks' runs.
#include "tools/session_pool.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <new>
#include <numeric>
#include <set>
#include <stdexcept>
#include <thread>

#include "engine/parallel_for.h"
#include "ppo/learner.h"
#include "tools/progress_bar.h"
#include "tools/run_dir.h"
#include "tools/stop_signal.h"

namespace gridppo::tools {
namespace fs = std::filesystem;
namespace {

// A run read back from its complete directory, never retrained: the same fields a session would return.
SessionResult ReadBack(const RunSpec& spec, const RunStatus& st) {
  SessionResult r;
  r.out_dir = spec.out_dir;
  r.timesteps = st.checkpoint->timesteps;
  r.train_seconds = st.checkpoint->train_seconds;
  r.clean = st.clean;
  r.study = st.study;
  return r;
}

// The newest modification time among the files a training session writes as it goes (progress.csv at every
// update, checkpoints/, eval.json at the end) in the given runs' directories: when it moves, some rank is alive.
fs::file_time_type NewestChange(const std::vector<RunSpec>& specs, const std::vector<size_t>& which) {
  fs::file_time_type newest = fs::file_time_type::min();
  std::error_code ec;
  for (size_t i : which) {
    const fs::path d = specs[i].out_dir;
    for (const fs::path& p : {d, d / "progress.csv", d / "checkpoints", d / "eval.json"}) {
      const fs::file_time_type t = fs::last_write_time(p, ec);
      if (!ec) newest = std::max(newest, t);
    }
  }
  return newest;
}

// The specs whose directories do not hold a complete run (a directory that cannot be read counts as missing).
std::vector<size_t> MissingRuns(const std::vector<RunSpec>& specs) {
  std::vector<size_t> missing;
  for (size_t i = 0; i < specs.size(); ++i) {
    try {
      if (RunDirStatus(specs[i].out_dir, specs[i].config).state == RunState::kComplete) continue;
    } catch (const std::exception&) {
    }
    missing.push_back(i);
  }
  return missing;
}

std::string ListRuns(const std::vector<RunSpec>& specs, const std::vector<size_t>& which) {
  std::string s;
  for (size_t i : which) s += fmt::format("  {} ({})\n", specs[i].label, specs[i].out_dir);
  return s;
}

}  // namespace

std::vector<int> RankShares(const std::vector<RunSpec>& specs, int ranks) {
  std::vector<size_t> order(specs.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return specs[a].config.run.total_timesteps > specs[b].config.run.total_timesteps;
  });
  std::vector<int> owner(specs.size(), 0);
  std::vector<int64_t> load(ranks, 0);
  for (size_t i : order) {
    const int r = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
    owner[i] = r;
    load[r] += specs[i].config.run.total_timesteps;
  }
  return owner;
}

int SessionThreads(int sessions) {
  return std::max(1, engine::AllowedParallelism() / std::max(1, sessions));
}

SweepResult RunSessions(const std::vector<RunSpec>& specs, int jobs, const std::string& title, bool quiet,
                        ppo::Communicator& comm, double rank_timeout) {
  if (jobs < 1) throw std::invalid_argument(fmt::format("--jobs must be >= 1 (got {})", jobs));
  std::set<std::string> dirs;
  for (const RunSpec& s : specs) {
    if (!dirs.insert(std::filesystem::path(s.out_dir).lexically_normal().string()).second) {
      throw std::invalid_argument(fmt::format("{}: two runs would share the run directory {} (listed twice?)", title,
                                              s.out_dir));
    }
  }
  const int ranks = comm.size(), rank = comm.rank();
  const std::vector<int> owner = RankShares(specs, ranks);
  std::vector<size_t> mine;
  for (size_t i = 0; i < specs.size(); ++i) {
    if (owner[i] == rank) mine.push_back(i);
  }
  // Longest first, so that the sweep does not end with one long run on one core while the others idle (the results
  // stay in spec order: each lands at its own index).
  std::stable_sort(mine.begin(), mine.end(), [&](size_t a, size_t b) {
    return specs[a].config.run.total_timesteps > specs[b].config.run.total_timesteps;
  });

  // Every refusal before any of this rank's runs trains or any directory is claimed: a config the learner would
  // refuse, a directory that is no run or another run's, a started run that is not whole (it would be replaced).
  // Only this rank's runs: another rank may be claiming its own at this moment. On several ranks a refusal is this
  // rank's failed run, so that every rank still meets the others in the collectives below.
  std::string refused;
  for (size_t i : mine) {
    const RunSpec& s = specs[i];
    try {
      ppo::CheckTrainable(s.config, 1);
      if (RunDirStatus(s.out_dir, s.config).state == RunState::kStarted) CheckReplaceable(s.out_dir);
    } catch (const std::exception& e) {
      refused = fmt::format("{}: {}", s.label, e.what());
      break;
    }
  }
  if (!refused.empty()) {
    if (ranks == 1) throw std::runtime_error(refused);
    mine.clear();
  }

  SweepResult sweep;
  sweep.root = comm.root();
  sweep.results.resize(specs.size());
  ProgressBar bar(ranks > 1 ? fmt::format("{} [rank {}/{}]", title, rank, ranks) : title,
                  static_cast<int64_t>(mine.size()), "runs", quiet);
  std::atomic<size_t> next{0};
  std::atomic<int64_t> done{0};
  std::atomic<int> skipped{0}, resumed{0}, complete{0};
  std::mutex error_mu;
  std::string first_error = refused;
  const int workers = std::min<int>(jobs, static_cast<int>(mine.size()));
  const int threads = SessionThreads(workers);
  auto run_queue = [&] {
    for (size_t k = next++; k < mine.size(); k = next++) {
      if (StopRequested()) return;
      const RunSpec& spec = specs[mine[k]];
      bool stopped = false;
      try {
        RunDirLock lock(spec.out_dir);
        const RunStatus st = RunDirStatus(spec.out_dir, spec.config);
        SessionResult& r = sweep.results[mine[k]];
        if (st.state == RunState::kComplete) {
          r = ReadBack(spec, st);
          ++skipped;
        } else {
          if (st.state == RunState::kStarted) lock = ReplaceRunDir(spec.out_dir, std::move(lock));
          SessionOptions so;
          so.out_dir = spec.out_dir;
          so.resume = st.state == RunState::kResumable;
          resumed += so.resume;
          r = RunTrainingSession(spec.config, so, spec.label, /*quiet=*/true, lock);
        }
        stopped = r.stopped;
        if (!r.stopped) ++complete;
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mu);
        // A session's std::bad_alloc ends the sweep as a user error, exit 2, saying what it is.
        const bool memory = dynamic_cast<const std::bad_alloc*>(&e) != nullptr;
        if (first_error.empty()) {
          first_error = memory ? fmt::format("{}: out of memory ({})", spec.label, e.what())
                               : fmt::format("{}: {}", spec.label, e.what());
        }
      }
      if (!stopped) bar.Update(++done, spec.label);  // a stopped run is not done: the bar keeps its place
    }
  };
  auto worker = [&] {
    // Every loop of the session (the rollout's env blocks, the update's shards, evaluation) runs on these slots,
    // so `workers` sessions never start more threads than there are cores.
    engine::WorkerArena arena(threads);
    arena.Execute([&] { run_queue(); });
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < workers; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  bar.Finish();
  if (ranks == 1 && !first_error.empty()) throw std::runtime_error(first_error);

  if (ranks > 1) {
    // Wait for the other ranks while some unfinished run still changes on disk. A stop signal here ends the wait
    // too: this rank's sessions have checkpointed, and the job ends below.
    std::vector<size_t> others;
    for (size_t i = 0; i < specs.size(); ++i) {
      if (owner[i] != rank) others.push_back(i);
    }
    auto last_change = NewestChange(specs, others);
    auto last_progress = std::chrono::steady_clock::now();
    const bool all_arrived = comm.WaitForAll(
        [&] {
          if (StopRequested()) return false;
          const auto now = std::chrono::steady_clock::now();
          if (const auto change = NewestChange(specs, others); change != last_change) {
            last_change = change;
            last_progress = now;
          }
          return std::chrono::duration<double>(now - last_progress).count() < rank_timeout;
        },
        /*poll_seconds=*/std::min(2.0, std::max(0.1, rank_timeout / 10)));
    if (!all_arrived) {
      const std::vector<size_t> missing = MissingRuns(specs);
      std::fprintf(stderr,
                   "gridppo: %s: rank %d of %d gave up waiting for the other ranks (%s): %zu of %zu runs "
                   "missing:\n%sRun the same command again to train only these (complete runs are skipped, "
                   "interrupted ones resumed).\n",
                   title.c_str(), rank, ranks,
                   StopRequested() ? "stop signal"
                                   : fmt::format("no run changed on disk for {:g} s", rank_timeout).c_str(),
                   missing.size(), specs.size(), ListRuns(specs, missing).c_str());
      // After a stop signal the launcher is already ending the job (mpirun SIGTERMs every rank when one dies, as
      // Slurm does on scancel): leave at once, as a killed rank would, since MPI_Abort and MPI_Finalize would both
      // wait on a job that is being torn down. A hung peer is ended by MPI_Abort.
      if (const int sig = StopRequested(); sig != 0) {
        std::fflush(nullptr);
        std::_Exit(ExitCodeForSignal(sig));
      }
      comm.Abort(2);
    }
    // Counters over every rank, in one collective every rank reaches: skipped, resumed, failed, stopped.
    int64_t counts[4] = {skipped.load(), resumed.load(), first_error.empty() ? 0 : 1, StopRequested() != 0};
    comm.AllreduceSum(std::span<int64_t>(counts, 4));
    if (!first_error.empty()) throw std::runtime_error(first_error);
    if (counts[2] > 0) {
      throw std::runtime_error(fmt::format("{}: {} rank(s) had a failed run (their messages are above)", title,
                                           counts[2]));
    }
    skipped = static_cast<int>(counts[0]);
    resumed = static_cast<int>(counts[1]);
    if (!sweep.root) {
      sweep.stopped = counts[3] > 0 || StopRequested() != 0;
      return sweep;
    }
    // Rank 0 reads every other rank's run back from its directory, as a complete run of an earlier sweep.
    for (size_t i : others) {
      try {
        const RunStatus st = RunDirStatus(specs[i].out_dir, specs[i].config);
        if (st.state != RunState::kComplete) continue;
        sweep.results[i] = ReadBack(specs[i], st);
        ++complete;
      } catch (const std::exception&) {
      }
    }
  }
  sweep.skipped = skipped;
  sweep.resumed = resumed;
  sweep.complete = complete;
  sweep.stopped = StopRequested() != 0 || complete < static_cast<int>(specs.size());
  if (sweep.stopped) sweep.missing = MissingRuns(specs);
  return sweep;
}

int ReportStoppedSweep(const SweepResult& sweep, const std::vector<RunSpec>& specs, const std::string& command,
                       const std::string& out) {
  const int sig = StopRequested();
  if (sweep.root) {
    std::fprintf(stderr,
                 "gridppo: %s stopped%s: %d of %zu runs complete, the interrupted ones checkpointed; no results "
                 "written. Missing:\n%sResume with the same command: gridppo %s ... --out %s (complete runs are "
                 "skipped, interrupted ones resumed)\n",
                 command.c_str(), sig != 0 ? fmt::format(" by signal {}", sig).c_str() : " on another rank",
                 sweep.complete, specs.size(), ListRuns(specs, sweep.missing).c_str(), command.c_str(), out.c_str());
  }
  return sig != 0 ? ExitCodeForSignal(sig) : 2;
}

}  // namespace gridppo::tools
