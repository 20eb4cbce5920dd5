// `gridppo train`: flags -> Config (preset, file, --set) -> run directory -> RunTrainingSession -> exit code
// (0 done, 130/143 stopped by SIGINT/SIGTERM after a checkpoint, 2 bad input or a failed run: a non-finite update,
// a checkpoint that could not be written, a run directory that is not empty or is in use by another writer; the
// message says which and that the previous checkpoint was kept).
//
// Under mpirun/srun with R > 1 ranks it is one data-parallel run (ppo/learner.h): rank 0 resolves and claims the run
// directory and sends the resolved config to the others, every rank trains its slice of env.n_envs, and only rank 0
// prints and writes.
#include <fmt/format.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "ppo/checkpoint.h"
#include "ppo/communicator.h"
#include "ppo/doing.h"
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
  int check_every = 10;
  bool force = false;
  CLI::Option* out_option = nullptr;
  CLI::Option* resume_option = nullptr;
};

// Rank 0's resolved target on every rank: the directory, whether it resumes, and the config as TOML (a resumed
// run's comes from rank 0's config.toml, which the other ranks need not see).
void ShareTarget(ppo::Communicator& comm, TrainTarget& target) {
  const std::string text =
      ppo::BroadcastString(comm, target.dir + '\0' + (target.resume ? "1" : "0") + '\0' + ppo::ToToml(target.config));
  if (comm.root()) return;
  const size_t a = text.find('\0'), b = text.find('\0', a + 1);
  target.dir = text.substr(0, a);
  target.resume = text.substr(a + 1, b - a - 1) == "1";
  target.config = ppo::Config{};
  ppo::ApplyToml(target.config, text.substr(b + 1), "rank 0's config");
  ppo::Validate(target.config);
}

int RunTrain(const TrainOptions& o) {
  // An empty path would silently mean "no flag": a new default run, or runs/<name>-<timestamp>.
  if (o.resume_option->count() > 0 && o.resume.empty()) {
    throw std::invalid_argument("--resume needs the run directory to continue (got '')");
  }
  if (o.out_option->count() > 0 && o.out.empty()) throw std::invalid_argument("--out needs a directory (got '')");
  ppo::Communicator& comm = ppo::WorldCommunicator();
  const bool ranks = comm.size() > 1;
  // First: --print-config needs no run directory, so the --out rule below is not the one to give.
  if (ranks && o.print_config) throw std::invalid_argument("--print-config runs without mpirun/srun");
  if (ranks && o.out.empty() && o.resume.empty()) {
    throw std::invalid_argument(fmt::format(
        "on {} MPI ranks, train needs --out DIR or --resume DIR (a default name has a timestamp, which the ranks "
        "would not agree on)",
        comm.size()));
  }
  TrainTarget target;
  RunDirLock lock;
  if (ranks) {
    // Rank 0 owns the run directory: it alone resolves and claims it; its errors end every rank.
    ppo::OnRoot(comm, [&] {
      target = ResolveTrainTarget(o.config, o.out, o.resume, o.force);
      target.ranks = comm.size();
      lock = ClaimRunDir(target);
    });
    ShareTarget(comm, target);
  } else {
    target = ResolveTrainTarget(o.config, o.out, o.resume, o.force);
  }
  const ppo::Config& cfg = target.config;
  const std::string& dir = target.dir;
  if (o.print_config) {
    std::cout << ppo::ToToml(cfg);
    return 0;
  }
  if (!ranks) lock = ClaimRunDir(target);
  const bool quiet = o.quiet || !comm.root();
  ThreadLimit threads(cfg.run.threads);
  InstallStopSignalHandlers();
  SessionOptions so;
  so.out_dir = dir;
  so.resume = target.resume;
  so.verbose = o.verbose;
  so.on_nonfinite = o.on_nonfinite == "rollback" ? NonFinitePolicy::kRollback : NonFinitePolicy::kStop;
  so.max_rollbacks = o.max_rollbacks;
  so.comm = ranks ? &comm : nullptr;
  so.check_every = o.check_every;
  const SessionResult r = [&] {
    // Building the learner and training allocate most of the run's memory: main's message names the run.
    ppo::Doing doing("training run " + dir);
    return RunTrainingSession(cfg, so, cfg.run.name, quiet, lock);
  }();
  if (r.stopped) {
    // On several ranks the stop may have come from another rank's signal (mpirun forwards SIGTERM to every rank,
    // not always at once): a rank that saw none reports SIGTERM's code.
    const int sig = StopRequested() != 0 ? StopRequested() : SIGTERM;
    if (!comm.root()) return ExitCodeForSignal(sig);
    const std::string launcher = ranks ? fmt::format("mpirun -np {} ", comm.size()) : std::string();
    std::fprintf(stderr,
                 "gridppo: stopped by signal %d after update at %lld timesteps; checkpoint written.\n"
                 "Resume with: %sgridppo train --resume %s\n",
                 sig, static_cast<long long>(r.timesteps), launcher.c_str(), dir.c_str());
    return ExitCodeForSignal(sig);
  }
  if (!quiet) {
    if (ranks && r.allreduce.minibatches > 0) {
      std::fprintf(stderr,
                   "gridppo: data-parallel on %d ranks: minibatch collectives %.3f s over %lld minibatches "
                   "(%.1f us, of which the gradient sum %.1f us; %lld bytes sent per minibatch on rank 0)\n",
                   comm.size(), r.allreduce.seconds, static_cast<long long>(r.allreduce.minibatches),
                   1e6 * r.allreduce.seconds / static_cast<double>(r.allreduce.minibatches),
                   1e6 * r.allreduce.gradient_seconds / static_cast<double>(r.allreduce.minibatches),
                   static_cast<long long>(r.allreduce.bytes / r.allreduce.minibatches));
    }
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
  cmd->add_option("--check-every", opts->check_every,
                  "On several MPI ranks: compare a hash of the ranks' parameters every N updates and stop with an "
                  "error if they differ (default 10; 0: never)")
      ->check(IntegerIn(0, 1000000));
  cmd->footer(
      "Examples:\n"
      "  gridppo train --preset phase1 --seed 1 --out runs/p1\n"
      "  gridppo train --preset phase4 --set ppo.lr=3e-4 --set env.n_envs=16 --config my.toml\n"
      "  gridppo train --preset phase2 --print-config\n"
      "  gridppo train --resume runs/p1\n"
      "  gridppo train --resume runs/p1 --set run.total_timesteps=200000   # train on to a larger budget\n"
      "  gridppo train --preset phase1 --seed 2 --out runs/p1 --force     # replace the run in runs/p1\n"
      "  gridppo train --preset phase4 --on-nonfinite=rollback --out runs/p4\n"
      "  mpirun -np 2 gridppo train --preset phase2 --set env.n_envs=16 --out runs/dp   # data-parallel, 8 envs/rank");
  cmd->callback([opts, &exit_code] { exit_code = RunTrain(*opts); });
}

}  // namespace gridppo::tools
