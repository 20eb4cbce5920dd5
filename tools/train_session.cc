// Progress bar, stop signal and learning curve around the library's run loop.
#include "tools/train_session.h"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

#include "tools/learning_curve.h"
#include "tools/progress_bar.h"
#include "tools/stop_signal.h"

namespace gridppo::tools {

ppo::SessionResult RunTrainingSession(const ppo::Config& cfg, ppo::SessionOptions options, const std::string& label,
                                      bool quiet) {
  ProgressBar bar(label, ppo::TrainedTimesteps(cfg), "steps", quiet);
  options.stop_requested = [] { return StopRequested() != 0; };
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
