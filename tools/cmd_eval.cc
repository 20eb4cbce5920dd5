// `gridppo eval RUN_OR_CHECKPOINT`: checkpoint -> LoadPolicy -> clean + study evaluations -> report / JSON,
// and eval.json in the run directory.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "ppo/checkpoint.h"
#include "tools/checkpoint_target.h"
#include "tools/commands.h"
#include "tools/config_options.h"
#include "tools/train_session.h"

namespace gridppo::tools {
namespace fs = std::filesystem;
namespace {

struct EvalCmdOptions {
  std::string target;
  int episodes = 0;  // 0: the run's run.eval_episodes
  bool stochastic = false;
  bool json = false;
  std::optional<int64_t> seed;
  bool quiet = false;
};

void RunEval(const EvalCmdOptions& o) {
  const CheckpointTarget target = ResolveCheckpoint(o.target);
  const fs::path ckpt(target.checkpoint);
  const fs::path run_dir(target.run_dir);
  ppo::LoadedPolicy policy = ppo::LoadPolicy(target.checkpoint);
  ppo::Config& cfg = policy.config;
  if (o.seed) cfg.run.seed = *o.seed;
  ThreadLimit threads(cfg.run.threads);
  const int episodes = o.episodes > 0 ? o.episodes : cfg.run.eval_episodes;
  ppo::EvalResult clean, study;
  EvaluateBoth(policy.net, policy.vecnorm, cfg, episodes, !o.stochastic, clean, study);
  const std::string json = EvalJson(clean, study);
  if (!run_dir.empty()) ppo::WriteRunFile((run_dir / "eval.json").string(), json + "\n");
  if (o.json) {
    std::cout << nlohmann::json::parse(json).dump() << "\n";
    return;
  }
  std::cout << fmt::format(
      "{} ({} episodes, {})\n"
      "  success rate        {:.2f}%\n"
      "  mean steps          {:.2f}   (failures count {} steps)\n"
      "  steps on success    {:.2f}\n"
      "  mean raw return     {:.4f}\n"
      "  optimality ratio    {:.3f}   (steps / BFS shortest path, solvable layouts)\n"
      "  solvable layouts    {:.2f}%\n"
      "study protocol (stochastic, normalization updating): success {:.2f}%, mean steps {:.2f}, "
      "Avg. Reward Value {:.3f}\n",
      ckpt.string(), clean.episodes, clean.deterministic ? "deterministic" : "stochastic", 100 * clean.success_rate,
      clean.mean_steps, cfg.env.MaxSteps(), clean.mean_steps_success, clean.mean_return, clean.optimality_ratio,
      100 * clean.solvable_fraction, 100 * study.success_rate, study.mean_steps, study.study_avg_reward);
}

}  // namespace

void RegisterEval(CLI::App& app) {
  auto opts = std::make_shared<EvalCmdOptions>();
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate a run's latest checkpoint (or a checkpoint file)");
  cmd->add_option("target", opts->target, "Run directory or .safetensors checkpoint")->required();
  cmd->add_option("--episodes", opts->episodes, "Episodes per protocol (default: the run's run.eval_episodes, 5000)");
  cmd->add_flag("--stochastic", opts->stochastic, "Sample actions in the clean protocol instead of argmax");
  cmd->add_flag("--json", opts->json, "Print one JSON object");
  cmd->add_option("--seed", opts->seed, "Training seed to derive the eval seed from (default: the run's)");
  cmd->add_flag("--quiet", opts->quiet, "No progress output");
  cmd->footer(
      "Examples:\n"
      "  gridppo eval runs/p1\n"
      "  gridppo eval runs/p1/checkpoints/best.safetensors --episodes 1000 --json");
  cmd->callback([opts] { RunEval(*opts); });
}

}  // namespace gridppo::tools
