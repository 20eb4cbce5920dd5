// Progress of long work -> stderr: a redrawn bar with percentage, rate and ETA on a TTY, plain periodic lines
// otherwise (logs, CI), nothing with --quiet. The rate and ETA count only this session's work (a resumed run's bar
// starts at its checkpoint); Finish shows where the work ended, so a stopped run never shows 100%.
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
  // total: units of work (env steps, episodes, runs); unit: what the rate counts ("steps", "runs"); start: the
  // units already done before this session (a resumed run's checkpoint), shown in the position, not in the rate.
  ProgressBar(std::string label, int64_t total, std::string unit, bool quiet, int64_t start = 0);
  ~ProgressBar();
  void Update(int64_t done, const std::string& note = "");
  // The last line, at the last Update's position ("stopped" in place of the ETA when short of total).
  void Finish(const std::string& note = "");

  // "00:07", "1:02:03".
  static std::string FormatDuration(double seconds);
  // "12.3k", "1.20M".
  static std::string FormatRate(double per_second);

 private:
  void Print(int64_t done, const std::string& note, bool final);

  std::string label_, unit_;
  int64_t total_, start_done_, done_;
  int64_t printed_done_ = -1;  // the position of the last line printed
  bool quiet_, tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_print_;
  int last_percent_ = -1;
  std::mutex mu_;
};

}  // namespace gridppo::tools
