// `gridppo train`: flags -> Config (preset, file, --set) -> run directory -> RunTrainingSession -> exit code
// (0 done, 130/143 stopped by SIGINT/SIGTERM after a checkpoint, 2 bad input or a failed run: a non-finite update,
// a checkpoint that could not be written, a run directory that is not empty or is in use by another writer; the
// message says which and that the previous checkpoint was kept).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "ppo/checkpoint.h"
#include "tools/commands.h"
#include "tools/config_options.h"
#include "tools/numeric_flags.h"
#include "tools/stop_signal.h"
#include "tools/train_session.h"

namespace gridppo::tools {
namespace {

struct TrainOptions {
  ConfigOptions config;
  std::string out;
  std::string resume;
  bool print_config = false;
  bool quiet = false;
  int verbose = 0;
  std::string on_nonfinite = "stop";
  int max_rollbacks = 3;
  bool force = false;
  CLI::Option* out_option = nullptr;
  CLI::Option* resume_option = nullptr;
};

int RunTrain(const TrainOptions& o) {
  // An empty path would silently mean "no flag": a new default run, or runs/<name>-<timestamp>.
  if (o.resume_option->count() > 0 && o.resume.empty()) {
    throw std::invalid_argument("--resume needs the run directory to continue (got '')");
  }
  if (o.out_option->count() > 0 && o.out.empty()) throw std::invalid_argument("--out needs a directory (got '')");
  const TrainTarget target = ResolveTrainTarget(o.config, o.out, o.resume, o.force);
  const ppo::Config& cfg = target.config;
  const std::string& dir = target.dir;
  if (o.print_config) {
    std::cout << ppo::ToToml(cfg);
    return 0;
  }
  const RunDirLock lock = ClaimRunDir(target);
  ThreadLimit threads(cfg.run.threads);
  InstallStopSignalHandlers();
  SessionOptions so;
  so.out_dir = dir;
  so.resume = target.resume;
  so.verbose = o.verbose;
  so.on_nonfinite = o.on_nonfinite == "rollback" ? NonFinitePolicy::kRollback : NonFinitePolicy::kStop;
  so.max_rollbacks = o.max_rollbacks;
  const SessionResult r = RunTrainingSession(cfg, so, cfg.run.name, o.quiet, lock);
  if (r.stopped) {
    const int sig = StopRequested();
    std::fprintf(stderr,
                 "gridppo: stopped by signal %d after update at %lld timesteps; checkpoint written.\n"
                 "Resume with: gridppo train --resume %s\n",
                 sig, static_cast<long long>(r.timesteps), dir.c_str());
    return ExitCodeForSignal(sig);
  }
  if (!o.quiet) {
    std::fprintf(stderr, "gridppo: trained %lld timesteps in %.2f s (%.0f steps/s) -> %s\n",
                 static_cast<long long>(r.timesteps), r.train_seconds,
                 r.train_seconds > 0 ? r.timesteps / r.train_seconds : 0.0, dir.c_str());
    if (r.clean.episodes > 0) {
      std::fprintf(stderr, "gridppo: eval (%d episodes, deterministic): success %.1f%%, mean steps %.1f\n",
                   r.clean.episodes, 100 * r.clean.success_rate, r.clean.mean_steps);
    }
  }
  return 0;
}

}  // namespace

void RegisterTrain(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand("train", "Train one PPO/OPPO+ run into a run directory");
  opts->config.AddTo(*cmd);
  opts->out_option = cmd->add_option(
      "--out", opts->out, "Run directory (default runs/<name>-<timestamp>); must be empty or new unless --force");
  opts->resume_option = cmd->add_option(
      "--resume", opts->resume,
      "Continue the run in this directory from its latest checkpoint, with the config in its config.toml: "
      "--preset, --config, --set, --seed, --out and --force are refused with it, but --set "
      "run.total_timesteps=N (train on to a new budget) and --threads");
  cmd->add_flag("--force", opts->force,
                "Replace a non-empty --out directory whole (the old run is removed once the new one is created)");
  cmd->add_flag("--print-config", opts->print_config, "Print the effective config as TOML and exit");
  cmd->add_flag("--quiet", opts->quiet, "No progress output");
  cmd->add_option("--verbose", opts->verbose, "1: print SB3's logger table after every update")->check(IntegerIn(0, 1));
  cmd->add_option("--on-nonfinite", opts->on_nonfinite,
                  "stop: a non-finite loss/gradient/parameter ends the run with an error (default); rollback: "
                  "reload the last checkpoint, halve ppo.lr and continue")
      ->check(CLI::IsMember({"stop", "rollback"}));
  cmd->add_option("--max-rollbacks", opts->max_rollbacks,
                  "With --on-nonfinite=rollback: rollbacks allowed per run directory before stopping (default 3)")
      ->check(IntegerIn(0, 1000));
  cmd->footer(
      "Examples:\n"
      "  gridppo train --preset phase1 --seed 1 --out runs/p1\n"
      "  gridppo train --preset phase4 --set ppo.lr=3e-4 --set env.n_envs=16 --config my.toml\n"
      "  gridppo train --preset phase2 --print-config\n"
      "  gridppo train --resume runs/p1\n"
      "  gridppo train --resume runs/p1 --set run.total_timesteps=200000   # train on to a larger budget\n"
      "  gridppo train --preset phase1 --seed 2 --out runs/p1 --force     # replace the run in runs/p1\n"
      "  gridppo train --preset phase4 --on-nonfinite=rollback --out runs/p4");
  cmd->callback([opts, &exit_code] { exit_code = RunTrain(*opts); });
}

}  // namespace gridppo::tools
