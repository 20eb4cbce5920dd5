// Per-update diagnostics: Record(key, value) during an update -> Dump() -> one progress.csv row + SB3's console table.
//
// The keys are SB3's logger keys (train/approx_kl, rollout/ep_rew_mean, time/fps, ...). The CSV header is fixed at
// construction so every row has the same columns; a key not recorded in an update leaves its cell empty, as SB3's
// CSV writer does. Rows are flushed at every Dump, so a killed run loses at most the update in progress.
//
// Threading: one owner (the learner thread).
#pragma once

#include <cstdint>
#include <cstdio>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace gridppo::ppo {

// The last 100 finished episodes (SB3's ep_info_buffer): raw return and length.
class EpisodeInfoBuffer {
 public:
  static constexpr size_t kCapacity = 100;
  void Add(double episode_return, int length);
  bool empty() const { return returns_.empty(); }
  double MeanReturn() const;
  double MeanLength() const;
  // The whole window, oldest first (for checkpoints).
  const std::deque<double>& returns() const { return returns_; }
  const std::deque<int>& lengths() const { return lengths_; }
  void Clear();

 private:
  std::deque<double> returns_;
  std::deque<int> lengths_;
};

class ProgressLogger {
 public:
  // csv_path empty: no file. Appends to an existing file when `append` (a resumed run), else truncates.
  ProgressLogger(std::vector<std::string> keys, const std::string& csv_path, bool append, int verbose);
  ~ProgressLogger();
  ProgressLogger(const ProgressLogger&) = delete;
  ProgressLogger& operator=(const ProgressLogger&) = delete;

  // Unknown keys are a programming error (they would silently miss the CSV): asserted.
  void Record(const std::string& key, double value);
  // Writes the recorded values (CSV row and, when verbose >= 1, the console table on stdout) and clears them.
  void Dump();
  const std::vector<std::string>& keys() const { return keys_; }
  // The errno of the console table's first failed write (a closed pipe, a full disk), 0 while stdout takes it. A
  // failed table stops neither the update nor the CSV row: the trainer ends the run at this update's checkpoint, and
  // the table is not written again.
  int stdout_error() const { return stdout_error_; }
  // The values recorded since the last Dump.
  std::optional<double> Get(const std::string& key) const;

  // SB3's HumanOutputFormat table for a set of key/values (exposed for tests).
  static std::string FormatTable(const std::map<std::string, double>& values);

 private:
  std::vector<std::string> keys_;
  std::map<std::string, double> values_;
  std::FILE* csv_ = nullptr;
  int verbose_;
  int stdout_error_ = 0;
};

}  // namespace gridppo::ppo
