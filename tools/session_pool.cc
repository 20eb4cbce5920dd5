// A work queue of training sessions over a few std::threads (each session uses TBB inside as needed).
#include "tools/session_pool.h"

#include <fmt/format.h>

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "tools/progress_bar.h"
#include "tools/stop_signal.h"

namespace gridppo::tools {

std::vector<SessionResult> RunSessions(const std::vector<RunSpec>& specs, int jobs, const std::string& title,
                                       bool quiet) {
  if (jobs < 1) throw std::invalid_argument(fmt::format("--jobs must be >= 1 (got {})", jobs));
  std::vector<SessionResult> results(specs.size());
  ProgressBar bar(title, static_cast<int64_t>(specs.size()), "runs", quiet);
  std::atomic<size_t> next{0};
  std::atomic<int64_t> done{0};
  std::mutex error_mu;
  std::string first_error;
  auto worker = [&] {
    for (size_t i = next++; i < specs.size(); i = next++) {
      if (StopRequested()) return;
      try {
        SessionOptions so;
        so.out_dir = specs[i].out_dir;
        results[i] = RunTrainingSession(specs[i].config, so, specs[i].label, /*quiet=*/true);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mu);
        if (first_error.empty()) first_error = fmt::format("{}: {}", specs[i].label, e.what());
      }
      bar.Update(++done, specs[i].label);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min<int>(jobs, static_cast<int>(specs.size())); ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  bar.Finish();
  if (!first_error.empty()) throw std::runtime_error(first_error);
  if (StopRequested()) throw std::runtime_error(title + " interrupted; the finished runs are on disk");
  return results;
}

}  // namespace gridppo::tools
