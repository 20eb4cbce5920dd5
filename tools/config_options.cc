// Shared config flags of the training subcommands, and the TBB thread cap.
#include "tools/config_options.h"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <ctime>
#include <limits>
#include <stdexcept>

#include "tools/name_flags.h"
#include "tools/numeric_flags.h"

namespace gridppo::tools {

void SweepOptions::AddTo(CLI::App& cmd, const std::string& seeds_help, const std::string& episodes_help) {
  cmd.add_option("--seeds", seeds, seeds_help)->capture_default_str()->check(IntegerIn(1, 1000));
  cmd.add_option("--episodes", episodes, episodes_help)->capture_default_str()
      ->check(IntegerIn(1, std::numeric_limits<int>::max()));
  cmd.add_option("--jobs", jobs, "Runs trained concurrently")->capture_default_str()
      ->check(IntegerIn(1, ppo::kMaxThreads));
  cmd.add_option("--out", out,
                 "Output directory; run again after an interruption to continue: complete runs (eval.json and final "
                 "checkpoint) are skipped, interrupted ones resumed")
      ->capture_default_str()
      ->check(NonEmpty("a directory"));
  cmd.add_option("--set", sets, "KEY=VALUE override for every run (repeatable)");
  cmd.add_flag("--quiet", quiet, "No progress output");
  cmd.add_option("--rank-timeout", rank_timeout,
                 "Under mpirun/srun: seconds in which no unfinished run changes on disk before the ranks stop "
                 "waiting for a dead or hung rank, list the missing runs and end the job")
      ->capture_default_str()->check(CLI::Range(0.1, 1e9));
}

void SweepOptions::CheckSets(const std::string& command) const {
  // The keys the sweep sets per run itself, after every --set: such a --set would be overridden without a word.
  const struct {
    const char* key;
    std::string instead;
  } kOwn[] = {{"run.seed", "seeds 1..N: use --seeds N"},
              {"run.eval_episodes", "use --episodes"},
              {"run.name", "each run is named after its " + std::string(command == "ablate" ? "variant" : "phase")}};
  for (const std::string& set : sets) {
    std::string key = set.substr(0, set.find('='));
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    for (const auto& own : kOwn) {
      if (key == own.key) {
        throw std::invalid_argument(
            fmt::format("--set {}: {} sets {} for every run itself ({})", set, command, own.key, own.instead));
      }
    }
  }
}

void ConfigOptions::AddTo(CLI::App& cmd, const std::string& default_preset) {
  preset = default_preset;
  preset_option_ = cmd.add_option("--preset", preset, "Preset to start from (" + fmt::format("{}", fmt::join(ppo::PresetNames(), ", ")) +
                                         ")")
      ->capture_default_str();
  cmd.add_option("--config", config_file, "TOML file applied on top of the preset")->check(NonEmpty("a TOML file"));
  cmd.add_option("--set", sets, "KEY=VALUE override applied last, e.g. --set ppo.lr=3e-4 (repeatable)");
  cmd.add_option("--seed", seed, "Shorthand for --set run.seed=S")
      ->check(IntegerIn(0, std::numeric_limits<std::int64_t>::max()));
  cmd.add_option("--threads", threads, "Shorthand for --set run.threads=N (0 = all cores)")
      ->check(IntegerIn(0, ppo::kMaxThreads));
}

ppo::Config ConfigOptions::Load() const {
  if (preset.empty()) {
    throw std::invalid_argument(
        fmt::format("--preset must name a preset: one of {} (got '')", fmt::join(ppo::PresetNames(), ", ")));
  }
  std::vector<std::string> all = sets;
  if (seed) all.push_back(fmt::format("run.seed={}", *seed));
  if (threads) all.push_back(fmt::format("run.threads={}", *threads));
  ppo::Config cfg = ppo::LoadConfig(preset, config_file.empty() ? std::nullopt : std::optional(config_file), all);
  // An empty run.name means "named after the preset" (below): one given empty on purpose would be silently replaced.
  for (const std::string& set : sets) {
    std::string key = set.substr(0, set.find('='));
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    if (key == "run.name" && cfg.run.name.empty()) {
      throw std::invalid_argument(fmt::format(
          "--set {}: run.name must not be empty (got \"\"); leave it out to name the run after its preset", set));
    }
  }
  if (cfg.run.name.empty()) cfg.run.name = preset;
  return cfg;
}

struct ThreadLimit::Impl {
  explicit Impl(size_t n) : control(tbb::global_control::max_allowed_parallelism, n) {}
  tbb::global_control control;
};

ThreadLimit::ThreadLimit(int threads) : impl_(threads > 0 ? new Impl(static_cast<size_t>(threads)) : nullptr) {}
ThreadLimit::~ThreadLimit() { delete impl_; }

std::string DefaultRunDir(const std::string& name) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  return fmt::format("runs/{}-{}", name, stamp);
}

}  // namespace gridppo::tools
