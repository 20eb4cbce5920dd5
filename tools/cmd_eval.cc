// `gridppo eval RUN_OR_CHECKPOINT`: checkpoint -> LoadPolicy -> clean + study evaluations -> report / JSON on
// stdout (flushed and checked), then (for a run directory) RUN/eval.json replaced atomically; a failed write of
// either exits 2, and a failed print leaves eval.json as it was.
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>

#include <nlohmann/json.hpp>

#include "ppo/checkpoint.h"
#include "tools/checkpoint_target.h"
#include "tools/commands.h"
#include "tools/config_options.h"
#include "tools/numeric_flags.h"
#include "tools/run_dir.h"
#include "tools/standard_output.h"
#include "tools/train_session.h"

namespace gridppo::tools {
namespace fs = std::filesystem;
namespace {

struct EvalCmdOptions {
  std::string target;
  std::optional<int> episodes;  // default: the run's run.eval_episodes
  bool stochastic = false;
  bool json = false;
  std::optional<int64_t> seed;
  bool quiet = false;
};

void RunEval(const EvalCmdOptions& o) {
  const CheckpointTarget target = ResolveCheckpoint(o.target);
  const fs::path ckpt(target.checkpoint);
  const fs::path run_dir(target.run_dir);
  // A run directory's eval.json is written under the run's lock, so an eval never races a training of the run (whose
  // final evaluation would be replaced by a mid-run checkpoint's figures, or the other way round). A directory no
  // one can write (a read-only archive) has no writer to race: the result is printed, and the write then fails.
  std::optional<RunDirLock> lock;
  if (!run_dir.empty() && ::access(run_dir.c_str(), W_OK) == 0) lock.emplace(run_dir.string());
  ppo::LoadedPolicy policy = ppo::LoadPolicy(target.checkpoint);
  ppo::Config& cfg = policy.config;
  if (o.seed) {
    cfg.run.seed = *o.seed;
    ppo::Validate(cfg);  // the eval seed is seed + run.eval_seed_offset: the config's own overflow rule
  }
  ThreadLimit threads(cfg.run.threads);
  const int episodes = o.episodes.value_or(cfg.run.eval_episodes);
  ppo::EvalResult clean, study;
  EvaluateBoth(policy.net, policy.vecnorm, cfg, episodes, !o.stochastic, clean, study);
  const ppo::CheckpointProgress from = ppo::ReadCheckpointProgress(target.checkpoint);
  const std::string json = EvalJson(clean, study, ppo::EvalProvenance{"eval", from.identity, from.timesteps});
  // The result reaches stdout first, so a failed eval.json write (exit 2) does not lose it.
  if (o.json) {
    std::cout << nlohmann::json::parse(json).dump() << "\n";
  } else {
    // Only where some layout's shortest path is undefined (engine/shortest_path.h), so RobotToExit's text stays.
    const std::string undefined =
        clean.undefined_fraction > 0
            ? fmt::format("  undefined optimum   {:.2f}%   (no fixed shortest path, or over the BFS budget)\n",
                          100 * clean.undefined_fraction)
            : "";
    std::cout << fmt::format(
        "{} ({} episodes, {})\n"
        "  success rate        {:.2f}%\n"
        "  mean steps          {:.2f}   (failures count {} steps)\n"
        "  steps on success    {:.2f}\n"
        "  mean raw return     {:.4f}\n"
        "  optimality ratio    {:.3f}   (steps / BFS shortest path, solvable layouts)\n"
        "  solvable layouts    {:.2f}%\n"
        "{}"
        "study protocol (stochastic, normalization updating): success {:.2f}%, mean steps {:.2f}, "
        "Avg. Reward Value {:.3f}\n",
        ckpt.string(), clean.episodes, clean.deterministic ? "deterministic" : "stochastic", 100 * clean.success_rate,
        clean.mean_steps, cfg.env.MaxSteps(), clean.mean_steps_success, clean.mean_return, clean.optimality_ratio,
        100 * clean.solvable_fraction, undefined, 100 * study.success_rate, study.mean_steps, study.study_avg_reward);
  }
  // The result must have reached stdout before eval.json changes: a failed print (> /dev/full) exits 2 with the
  // file as it was.
  RequireStandardOutputWritten();
  if (!run_dir.empty()) ppo::WriteRunFile((run_dir / "eval.json").string(), json + "\n");
}

}  // namespace

void RegisterEval(CLI::App& app) {
  auto opts = std::make_shared<EvalCmdOptions>();
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate a run's latest checkpoint (or a checkpoint file)");
  cmd->add_option("target", opts->target, "Run directory or .safetensors checkpoint")->required();
  cmd->add_option("--episodes", opts->episodes, "Episodes per protocol (default: the run's run.eval_episodes, 5000)")
      ->check(IntegerIn(1, std::numeric_limits<int>::max()));
  cmd->add_flag("--stochastic", opts->stochastic, "Sample actions in the clean protocol instead of argmax");
  cmd->add_flag("--json", opts->json, "Print one JSON object");
  cmd->add_option("--seed", opts->seed, "Training seed to derive the eval seed from (default: the run's)")
      ->check(IntegerIn(0, std::numeric_limits<int64_t>::max()));
  cmd->add_flag("--quiet", opts->quiet, "No progress output");
  cmd->footer(
      "Given a run directory, the result also replaces RUN/eval.json (atomically: the old file or the new one, never\n"
      "half of one; a failed write exits 2). Given a checkpoint file, nothing is written.\n\n"
      "Examples:\n"
      "  gridppo eval runs/p1\n"
      "  gridppo eval runs/p1/checkpoints/best.safetensors --episodes 1000 --json");
  cmd->callback([opts] { RunEval(*opts); });
}

}  // namespace gridppo::tools
