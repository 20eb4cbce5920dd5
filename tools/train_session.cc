// RunTrainingSession: the learner loop plus everything a run directory needs around it.
#include "tools/train_session.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "ppo/checkpoint.h"
#include "ppo/progress_logger.h"
#include "tools/progress_bar.h"
#include "tools/stop_signal.h"

namespace gridppo::tools {
namespace fs = std::filesystem;

namespace {

void WriteTextAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", path.string()));
  }
  fs::rename(tmp, path);
}

void EnsureWritableDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create output directory {}: {}", dir.string(), ec.message()));
  const fs::path probe = dir / ".gridppo-write-test";
  std::ofstream out(probe);
  if (!out) throw std::runtime_error(fmt::format("output directory {} is not writable", dir.string()));
  out.close();
  fs::remove(probe, ec);
}

// Guards the run against a diverging loss: the update's losses and the new parameters must be finite, else the run
// stops before anything is written over the last good checkpoint.
void CheckFinite(const ppo::Learner& learner) {
  for (const char* key : {"train/loss", "train/value_loss", "train/policy_gradient_loss", "train/entropy_loss"}) {
    auto it = learner.diagnostics().find(key);
    if (it != learner.diagnostics().end() && !std::isfinite(it->second)) {
      throw std::runtime_error(fmt::format("update {}: {} is {} (non-finite); the last checkpoint was kept",
                                           learner.update(), key, it->second));
    }
  }
  for (float p : learner.net().params()) {
    if (!std::isfinite(p)) {
      throw std::runtime_error(fmt::format(
          "update {}: a policy parameter is non-finite; the last checkpoint was kept", learner.update()));
    }
  }
}

double Better(const ppo::EvalResult& r) { return r.success_rate * 1e6 - r.mean_steps; }

std::string SummaryMarkdown(const ppo::Config& cfg, const SessionResult& r) {
  std::string s = fmt::format("# gridppo run `{}`\n\n", r.out_dir);
  s += fmt::format("- preset/name: {}\n- seed: {}\n- timesteps: {}\n- training time: {:.2f} s (rollout {:.2f} s, "
                   "GAE {:.3f} s, update {:.2f} s)\n- env steps/s: {:.0f}\n\n",
                   cfg.run.name.empty() ? "(custom)" : cfg.run.name, cfg.run.seed, r.timesteps, r.train_seconds,
                   r.split.rollout, r.split.gae, r.split.update,
                   r.train_seconds > 0 ? static_cast<double>(r.timesteps) / r.train_seconds : 0.0);
  if (r.clean.episodes > 0) {
    s += "| protocol | episodes | success | mean steps | steps on success | optimality ratio | study Avg. Reward |\n";
    s += "|---|---|---|---|---|---|---|\n";
    for (const ppo::EvalResult* e : {&r.clean, &r.study}) {
      s += fmt::format("| {} | {} | {:.1f}% | {:.1f} | {:.2f} | {:.3f} | {} |\n",
                       e->study_protocol ? "study (stochastic, stats updating)"
                                         : (e->deterministic ? "clean (deterministic)" : "clean (stochastic)"),
                       e->episodes, 100 * e->success_rate, e->mean_steps, e->mean_steps_success, e->optimality_ratio,
                       e->study_protocol ? fmt::format("{:.3f}", e->study_avg_reward) : std::string("-"));
    }
  }
  return s;
}

}  // namespace

void EvaluateBoth(const ppo::Learner& learner, const ppo::Config& cfg, int episodes, bool deterministic,
                  ppo::EvalResult& clean, ppo::EvalResult& study) {
  ppo::EvalOptions o;
  o.episodes = episodes;
  o.deterministic = deterministic;
  o.seed = static_cast<uint64_t>(ppo::EvalSeed(cfg));
  clean = ppo::Evaluate(learner.net(), learner.net().params(), learner.vecnorm(), cfg.env, o);
  o.study_protocol = true;
  study = ppo::Evaluate(learner.net(), learner.net().params(), learner.vecnorm(), cfg.env, o);
}

std::string EvalJson(const ppo::EvalResult& clean, const ppo::EvalResult& study) {
  nlohmann::json j = nlohmann::json::parse(ppo::ToJson(clean));
  j["study_avg_reward"] = std::isfinite(study.study_avg_reward) ? nlohmann::json(study.study_avg_reward) : nullptr;
  j["study"] = nlohmann::json::parse(ppo::ToJson(study));
  return j.dump(2);
}

SessionResult RunTrainingSession(const ppo::Config& cfg, const SessionOptions& opt) {
  const fs::path dir(opt.out_dir);
  EnsureWritableDir(dir);
  EnsureWritableDir(dir / "checkpoints");
  const fs::path latest = dir / "checkpoints" / "latest.safetensors";
  const fs::path best = dir / "checkpoints" / "best.safetensors";

  ppo::Learner learner(cfg);
  if (opt.resume) {
    if (!fs::exists(latest)) {
      throw std::runtime_error(fmt::format("cannot resume: {} does not exist", latest.string()));
    }
    ppo::LoadCheckpoint(latest.string(), learner);
  } else {
    WriteTextAtomically(dir / "config.toml", ppo::ToToml(cfg));
  }
  ppo::ProgressLogger logger(ppo::LearnerLogKeys(), (dir / "progress.csv").string(), opt.resume, opt.verbose);
  learner.set_logger(&logger);

  SessionResult result;
  result.out_dir = dir.string();
  ProgressBar bar(opt.label, ppo::TrainedTimesteps(cfg), "steps", opt.quiet);
  double best_score = -1e300;
  const auto t0 = std::chrono::steady_clock::now();
  while (!learner.Done()) {
    learner.RunUpdate();
    CheckFinite(learner);
    const bool periodic = cfg.run.checkpoint_every > 0 && learner.update() % cfg.run.checkpoint_every == 0;
    const bool stop = StopRequested() != 0;
    if (periodic || learner.Done() || stop) {
      ppo::SaveCheckpoint(latest.string(), learner);
      if (periodic) {
        ppo::SaveCheckpoint((dir / "checkpoints" / fmt::format("update_{:06d}.safetensors", learner.update())).string(),
                            learner);
      }
    }
    if ((periodic || learner.Done()) && opt.evaluate) {
      // A quick deterministic check picks the best checkpoint; the final evaluation below is the full one.
      ppo::EvalOptions quick;
      quick.episodes = std::min(500, cfg.run.eval_episodes);
      quick.seed = static_cast<uint64_t>(ppo::EvalSeed(cfg)) + 1;
      const ppo::EvalResult q =
          ppo::Evaluate(learner.net(), learner.net().params(), learner.vecnorm(), cfg.env, quick);
      if (Better(q) > best_score) {
        best_score = Better(q);
        ppo::SaveCheckpoint(best.string(), learner);
      }
    }
    if (opt.on_update) opt.on_update(learner);
    const auto& d = learner.diagnostics();
    auto it = d.find("rollout/ep_rew_mean");
    bar.Update(learner.num_timesteps(),
               it == d.end() ? "" : fmt::format("ep_rew_mean {:.3f}", it->second));
    if (stop) {
      result.stopped = true;
      break;
    }
  }
  result.train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.timesteps = learner.num_timesteps();
  result.split = learner.time_split();
  bar.Finish();
  if (!result.stopped && opt.evaluate) {
    EvaluateBoth(learner, cfg, cfg.run.eval_episodes, true, result.clean, result.study);
    WriteTextAtomically(dir / "eval.json", EvalJson(result.clean, result.study) + "\n");
  }
  WriteTextAtomically(dir / "summary.md", SummaryMarkdown(cfg, result));
  return result;
}

}  // namespace gridppo::tools
