// The config flags every training subcommand shares: --preset, --config, --set KEY=VALUE (repeatable), --seed,
// --threads -> ppo::LoadConfig (preset, then file, then each --set, then --seed) -> a validated Config.
//
// Threading: main thread only (CLI parsing).
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "ppo/config.h"

namespace gridppo::tools {

// The flags every sweep (reproduce, ablate) shares, with one set of bounds: seeds per variant, evaluation episodes
// per run, runs trained at once, the output directory (whose run directories are the unit of resumption), --set for
// every run and --quiet. Each sweep sets its own defaults and words for what a seed and an episode are.
struct SweepOptions {
  int seeds = 3;
  int episodes = 1000;
  int jobs = 2;
  std::string out;
  std::vector<std::string> sets;
  bool quiet = false;
  double rank_timeout = 600;  // under MPI: seconds without progress on disk before a waiting rank gives up

  void AddTo(CLI::App& cmd, const std::string& seeds_help, const std::string& episodes_help);
  // Throws std::invalid_argument for a --set of a key the sweep sets per run itself (run.seed, run.eval_episodes,
  // run.name), which it would silently override. `command` is "reproduce" or "ablate".
  void CheckSets(const std::string& command) const;
};

struct ConfigOptions {
  std::string preset = "phase1";
  std::string config_file;
  std::vector<std::string> sets;
  std::optional<int64_t> seed;
  std::optional<int> threads;

  void AddTo(CLI::App& cmd, const std::string& default_preset = "phase1");
  // Throws std::invalid_argument for an empty --preset.
  ppo::Config Load() const;
  // True when --preset was on the command line (not only its default).
  bool PresetGiven() const { return preset_option_ != nullptr && preset_option_->count() > 0; }

 private:
  CLI::Option* preset_option_ = nullptr;
};

// Caps TBB at cfg.run.threads (0 = every core) for the life of the returned object.
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  Impl* impl_;
};

// "runs/<name>-<YYYYmmdd-HHMMSS>" under the current directory.
std::string DefaultRunDir(const std::string& name);

}  // namespace gridppo::tools
