// Progress of long work -> stderr: a redrawn bar with percentage, rate and ETA on a TTY, plain periodic lines
// otherwise (logs, CI), nothing with --quiet.
//
// Threading: Update/Finish may be called from any thread; calls are serialized by an internal mutex (this is a
// once-per-update path, never a hot loop).
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace gridppo::tools {

class ProgressBar {
 public:
  // total: units of work (env steps, episodes, runs); unit: what the rate counts ("steps", "runs").
  ProgressBar(std::string label, int64_t total, std::string unit, bool quiet);
  ~ProgressBar();
  void Update(int64_t done, const std::string& note = "");
  void Finish(const std::string& note = "");

  // "00:07", "1:02:03".
  static std::string FormatDuration(double seconds);
  // "12.3k", "1.20M".
  static std::string FormatRate(double per_second);

 private:
  void Print(int64_t done, const std::string& note, bool final);

  std::string label_, unit_;
  int64_t total_;
  bool quiet_, tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_print_;
  int last_percent_ = -1;
  std::mutex mu_;
};

}  // namespace gridppo::tools
