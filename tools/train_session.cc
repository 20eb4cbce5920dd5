// Progress bar, stop signal and learning curve around the library's run loop.
#include "tools/train_session.h"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

#include "tools/learning_curve.h"
#include "tools/progress_bar.h"
#include "tools/stop_signal.h"

namespace gridppo::tools {

TrainTarget ResolveTrainTarget(const ConfigOptions& config, const std::string& out, const std::string& resume) {
  if (!resume.empty()) {
    // A resumed run keeps its own config: the one it was started with, stored beside its checkpoints.
    const std::string config_path = (std::filesystem::path(resume) / "config.toml").string();
    if (!std::filesystem::exists(config_path)) {
      throw std::runtime_error(fmt::format("cannot resume: {} does not exist", config_path));
    }
    return {ppo::LoadConfig("", config_path, {}), resume, true};
  }
  ppo::Config cfg = config.Load();
  std::string dir = out.empty() ? DefaultRunDir(cfg.run.name) : out;
  return {std::move(cfg), std::move(dir), false};
}

ppo::SessionResult RunTrainingSession(const ppo::Config& cfg, ppo::SessionOptions options, const std::string& label,
                                      bool quiet) {
  ProgressBar bar(label, ppo::TrainedTimesteps(cfg), "steps", quiet);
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
  WriteLearningCurve(r.out_dir + "/progress.csv", (std::filesystem::path(r.out_dir) / "learning_curve.png").string());
  return r;
}

}  // namespace gridppo::tools
