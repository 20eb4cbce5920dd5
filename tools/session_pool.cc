// A work queue of training sessions over a few std::threads, each session in a worker arena of its share of the cores.
#include "tools/session_pool.h"

#include <fmt/format.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "engine/parallel_for.h"
#include "tools/progress_bar.h"
#include "tools/run_dir.h"
#include "tools/stop_signal.h"

namespace gridppo::tools {

int SessionThreads(int sessions) {
  return std::max(1, engine::AllowedParallelism() / std::max(1, sessions));
}

SweepResult RunSessions(const std::vector<RunSpec>& specs, int jobs, const std::string& title, bool quiet) {
  if (jobs < 1) throw std::invalid_argument(fmt::format("--jobs must be >= 1 (got {})", jobs));
  std::set<std::string> dirs;
  for (const RunSpec& s : specs) {
    if (!dirs.insert(std::filesystem::path(s.out_dir).lexically_normal().string()).second) {
      throw std::invalid_argument(fmt::format("{}: two runs would share the run directory {} (listed twice?)", title,
                                              s.out_dir));
    }
  }
  SweepResult sweep;
  sweep.results.resize(specs.size());
  ProgressBar bar(title, static_cast<int64_t>(specs.size()), "runs", quiet);
  std::atomic<size_t> next{0};
  std::atomic<int64_t> done{0};
  std::atomic<int> skipped{0}, resumed{0}, complete{0};
  std::mutex error_mu;
  std::string first_error;
  const int workers = std::min<int>(jobs, static_cast<int>(specs.size()));
  const int threads = SessionThreads(workers);
  auto run_queue = [&] {
    for (size_t i = next++; i < specs.size(); i = next++) {
      if (StopRequested()) return;
      const RunSpec& spec = specs[i];
      bool stopped = false;
      try {
        RunDirLock lock(spec.out_dir);
        const RunStatus st = RunDirStatus(spec.out_dir, spec.config);
        SessionResult& r = sweep.results[i];
        if (st.state == RunState::kComplete) {
          r.out_dir = spec.out_dir;
          r.timesteps = st.checkpoint->timesteps;
          r.train_seconds = st.checkpoint->train_seconds;
          r.clean = st.clean;
          r.study = st.study;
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
        if (first_error.empty()) first_error = fmt::format("{}: {}", spec.label, e.what());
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
  if (!first_error.empty()) throw std::runtime_error(first_error);
  sweep.skipped = skipped;
  sweep.resumed = resumed;
  sweep.complete = complete;
  sweep.stopped = StopRequested() != 0 || complete < static_cast<int>(specs.size());
  return sweep;
}

int ReportStoppedSweep(const SweepResult& sweep, size_t runs, const std::string& command, const std::string& out) {
  const int sig = StopRequested();
  std::fprintf(stderr,
               "gridppo: %s stopped by signal %d: %d of %zu runs complete, the interrupted ones checkpointed; no "
               "results written.\nResume with the same command: gridppo %s ... --out %s (complete runs are skipped, "
               "interrupted ones resumed)\n",
               command.c_str(), sig, sweep.complete, runs, command.c_str(), out.c_str());
  return sig != 0 ? ExitCodeForSignal(sig) : 2;
}

}  // namespace gridppo::tools
