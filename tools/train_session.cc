// Progress bar, stop signal and learning curve around the library's run loop.
#include "tools/train_session.h"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "ppo/learner.h"
#include "tools/learning_curve.h"
#include "tools/progress_bar.h"
#include "tools/stop_signal.h"

namespace gridppo::tools {

TrainTarget ResolveTrainTarget(const ConfigOptions& config, const std::string& out, const std::string& resume,
                               bool force) {
  if (!resume.empty()) {
    // A resumed run keeps its own config, the one it was started with, stored beside its checkpoints: a flag that
    // would change it is refused rather than ignored.
    const auto refuse = [&resume](const std::string& flag, const std::string& why) {
      return std::invalid_argument(fmt::format("--resume {}: {} cannot be used with --resume ({})", resume, flag, why));
    };
    const std::string fixed =
        "a resumed run keeps the config in its config.toml but for run.total_timesteps; start a new run to change it";
    if (config.PresetGiven()) throw refuse("--preset " + config.preset, fixed);
    if (!config.config_file.empty()) throw refuse("--config " + config.config_file, fixed);
    // A larger budget continues the run (the learning-rate schedules follow the new total from here on).
    std::vector<std::string> sets;
    for (const std::string& set : config.sets) {
      if (set.rfind("run.total_timesteps=", 0) != 0) throw refuse("--set " + set, fixed);
      sets.push_back(set);
    }
    if (config.seed) throw refuse(fmt::format("--seed {}", *config.seed), fixed);
    if (!out.empty()) throw refuse("--out " + out, "the run continues in its own directory");
    if (force) throw refuse("--force", "it replaces a run; --resume continues one");
    const std::string config_path = (std::filesystem::path(resume) / "config.toml").string();
    if (!std::filesystem::exists(config_path)) {
      throw std::runtime_error(fmt::format("cannot resume: {} does not exist", config_path));
    }
    if (config.threads) sets.push_back(fmt::format("run.threads={}", *config.threads));
    return {ppo::LoadConfig("", config_path, sets), resume, true, false};
  }
  ppo::Config cfg = config.Load();
  std::string dir = out.empty() ? DefaultRunDir(cfg.run.name) : out;
  return {std::move(cfg), std::move(dir), false, force};
}

RunDirLock ClaimRunDir(const TrainTarget& target) {
  // Every refusal before any side effect: a run the learner would refuse must neither replace the old run (--force)
  // nor create its directory.
  ppo::CheckTrainable(target.config, target.ranks);
  const bool replace = !target.resume && target.force && !IsEmptyRunDir(target.dir);
  if (replace) CheckReplaceable(target.dir);
  RunDirLock lock(target.dir);
  if (target.resume || IsEmptyRunDir(target.dir)) return lock;
  if (target.force) return ReplaceRunDir(target.dir, std::move(lock));
  throw std::runtime_error(fmt::format(
      "run directory {} is not empty: continue that run with `gridppo train --resume {}`, or replace it with --force",
      target.dir, target.dir));
}

ppo::SessionResult RunTrainingSession(const ppo::Config& cfg, ppo::SessionOptions options, const std::string& label,
                                      bool quiet, const RunDirLock& /*lock*/) {
  // A resumed bar starts at the checkpoint, so its rate counts this session's steps only.
  int64_t start = 0;
  if (options.resume) {
    try {
      start = ppo::ReadCheckpointProgress(ppo::ResumeCheckpoint(options.out_dir)).timesteps;
    } catch (const std::exception&) {
      // The session reports what is wrong with the checkpoint.
    }
  }
  ProgressBar bar(label, ppo::TrainedTimesteps(cfg), "steps", quiet, start);
  options.stop_requested = [caller = std::move(options.stop_requested)] {
    return StopRequested() != 0 || (caller && caller());
  };
  options.on_update = [&bar, next = std::move(options.on_update)](const ppo::Learner& learner) {
    if (next) next(learner);
    const auto& d = learner.diagnostics();
    auto it = d.find("rollout/ep_rew_mean");
    bar.Update(learner.num_timesteps(), it == d.end() ? "" : fmt::format("ep_rew_mean {:.3f}", it->second));
  };
  if (!quiet) options.on_rollback = [](const std::string& line) { std::fprintf(stderr, "\ngridppo: %s\n", line.c_str()); };
  const ppo::SessionResult r = ppo::RunTrainingSession(cfg, options);
  bar.Finish();
  // Rank 0 owns the run directory (data-parallel runs): the picture is its, like every other file there.
  if (options.comm == nullptr || options.comm->root()) {
    WriteLearningCurve(r.out_dir + "/progress.csv", (std::filesystem::path(r.out_dir) / "learning_curve.png").string());
  }
  return r;
}

}  // namespace gridppo::tools
