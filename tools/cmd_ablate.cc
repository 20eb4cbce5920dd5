// `gridppo ablate`: "Implementation Matters"-style ablation. Variants (phase 4 with one element off, phase 1 /
// phase1-vanilla with one element on) x seeds -> concurrent sessions -> IQM with 95% bootstrap CIs of success rate,
// mean steps and optimality ratio, plus training time -> ablation.md, ablation.csv. Interrupted, it exits 130/143
// with no results written; the same command again skips the complete runs and resumes the others.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <limits>

#include "ppo/trainer.h"
#include "tools/commands.h"
#include "tools/list_flags.h"
#include "tools/name_flags.h"
#include "tools/numeric_flags.h"
#include "tools/sweep_outputs.h"
#include "tools/interval_estimates.h"
#include "tools/session_pool.h"
#include "tools/stop_signal.h"

namespace gridppo::tools {
namespace fs = std::filesystem;
namespace {

struct Variant {
  std::string group;  // which family the variant belongs to
  std::string name;   // e.g. "phase4 - q_reward"
  std::string preset;
  std::vector<std::string> sets;
};

// The code-level optimizations, each as the override that switches it off (from a preset that has it on).
const std::vector<std::pair<std::string, std::vector<std::string>>>& CodeLevelOff() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> off = {
      {"orthogonal init", {"policy.init=default"}},
      {"tanh", {"policy.activation=relu"}},
      {"lr schedule", {"ppo.lr_schedule=constant"}},
      {"obs normalization", {"norm.norm_obs=false"}},
      {"reward normalization", {"norm.norm_reward=false"}},
      {"grad clipping", {"ppo.max_grad_norm=0"}},
  };
  return off;
}

// The theory reading's OPPO+ elements as overrides that switch each on with the values of the phase 4 preset.
std::vector<std::pair<std::string, std::vector<std::string>>> TheoryElementsOn() {
  const ppo::Config p4 = ppo::LoadConfig("phase4", std::nullopt, {});
  return {
      {"multi-batch", {fmt::format("oppo.multi_batch={}", p4.oppo.multi_batch)}},
      {"elliptical bonus",
       {"oppo.bonus=elliptical", fmt::format("oppo.beta0={}", p4.oppo.beta0),
        fmt::format("oppo.bonus_lambda={}", p4.oppo.bonus_lambda),
        p4.oppo.bonus_features == ppo::BonusFeatures::kStateAction ? "oppo.bonus_features=state_action"
                                                                   : "oppo.bonus_features=state"}},
      {"truncation", {"oppo.truncate=true"}},
  };
}

std::vector<Variant> AllVariants() {
  std::vector<Variant> v;
  // From the theory reading's phase 4, switch off each OPPO+ element and each code-level optimization.
  v.push_back({"theory-off", "phase4", "phase4", {}});
  const std::vector<std::pair<std::string, std::vector<std::string>>> theory_off = {
      {"multi-batch", {"oppo.multi_batch=1"}},
      {"elliptical bonus", {"oppo.bonus=none"}},
      {"truncation", {"oppo.truncate=false"}},
      {"action blocks (phi(s) only)", {"oppo.bonus_features=state"}},
      {"OPPO+ (all)", {"oppo.multi_batch=1", "oppo.bonus=none", "oppo.truncate=false"}},
  };
  for (const auto& [what, sets] : theory_off) v.push_back({"theory-off", "phase4 - " + what, "phase4", sets});
  for (const auto& [what, sets] : CodeLevelOff()) v.push_back({"theory-off", "phase4 - " + what, "phase4", sets});
  // From phase 1 and from phase 2 (plain PPO), switch each OPPO+ element of the theory reading on, then all.
  for (const std::string base : {"phase1", "phase2"}) {
    v.push_back({"theory-on", base, base, {}});
    std::vector<std::string> all;
    for (const auto& [what, sets] : TheoryElementsOn()) {
      v.push_back({"theory-on", base + " + " + what, base, sets});
      all.insert(all.end(), sets.begin(), sets.end());
    }
    v.push_back({"theory-on", base + " + OPPO+ (all)", base, all});
  }
  // The literal reading: from phase4-literal, switch off each element, to find what collapses it.
  v.push_back({"literal-off", "phase4-literal", "phase4-literal", {}});
  std::vector<std::pair<std::string, std::vector<std::string>>> literal_off = CodeLevelOff();
  literal_off.insert(literal_off.end(), {{"multi-batch", {"oppo.multi_batch=1"}},
                                         {"reward scaling", {"oppo.reward_scale=false"}},
                                         {"std bonus", {"oppo.bonus=none"}},
                                         {"q_reward", {"oppo.q_reward=false"}}});
  for (const auto& [what, sets] : literal_off) {
    v.push_back({"literal-off", "phase4-literal - " + what, "phase4-literal", sets});
  }
  // From the paper's prose reading of phase 1 (no code-level optimizations), switch each one on.
  v.push_back({"vanilla-on", "phase1-vanilla", "phase1-vanilla", {}});
  const std::vector<std::pair<std::string, std::vector<std::string>>> on_code = {
      {"orthogonal init", {"policy.init=orthogonal"}},
      {"tanh", {"policy.activation=tanh"}},
      {"lr schedule", {"ppo.lr_schedule=study", "ppo.lr=2.5e-4"}},
      {"obs normalization", {"norm.norm_obs=true"}},
      {"reward normalization", {"norm.norm_reward=true"}},
      {"grad clipping", {"ppo.max_grad_norm=0.5"}},
  };
  for (const auto& [what, sets] : on_code) {
    v.push_back({"vanilla-on", "phase1-vanilla + " + what, "phase1-vanilla", sets});
  }
  // From the study's phase 1 code, switch each element of the literal reading on.
  v.push_back({"literal-on", "phase1", "phase1", {}});
  const std::vector<std::pair<std::string, std::vector<std::string>>> on_oppo = {
      {"multi-batch", {"oppo.multi_batch=4"}},
      {"reward scaling", {"oppo.reward_scale=true"}},
      {"std bonus", {"oppo.bonus=study"}},
      {"q_reward", {"oppo.q_reward=true"}},
  };
  for (const auto& [what, sets] : on_oppo) v.push_back({"literal-on", "phase1 + " + what, "phase1", sets});
  return v;
}

const std::vector<std::string>& GroupNames() {
  static const std::vector<std::string> g = {"theory-off", "theory-on", "literal-off", "vanilla-on", "literal-on"};
  return g;
}

struct AblateOptions : SweepOptions {
  AblateOptions() {
    seeds = 10;
    episodes = 1000;
    out = "runs/ablate";
  }
  std::vector<std::string> groups{"theory-off", "theory-on"};
};

std::string Slug(const std::string& name) {
  std::string s;
  for (char c : name) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return s;
}

int RunAblate(const AblateOptions& o) {
  o.CheckSets("ablate");
  // The table's files are replaced only where a sweep wrote them: a user's ablation.csv in --out is refused here,
  // before anything trains.
  SweepOutputs outputs(o.out, {"ablation.csv", "ablation.md"});
  outputs.Check();
  for (const std::string& g : o.groups) {
    if (std::find(GroupNames().begin(), GroupNames().end(), g) == GroupNames().end()) {
      throw std::invalid_argument(fmt::format(
          "--groups must be a list of theory-off, theory-on, literal-off, vanilla-on, literal-on (got \"{}\")", g));
    }
  }
  std::vector<Variant> variants;
  for (const Variant& v : AllVariants()) {
    if (std::find(o.groups.begin(), o.groups.end(), v.group) != o.groups.end()) variants.push_back(v);
  }
  std::vector<RunSpec> specs;
  for (const Variant& v : variants) {
    for (int s = 1; s <= o.seeds; ++s) {
      std::vector<std::string> sets = v.sets;
      sets.insert(sets.end(), o.sets.begin(), o.sets.end());
      sets.push_back(fmt::format("run.seed={}", s));
      sets.push_back(fmt::format("run.eval_episodes={}", o.episodes));
      ppo::Config cfg = ppo::LoadConfig(v.preset, std::nullopt, sets);
      cfg.run.name = Slug(v.name);
      // Under the group: names are unique within a group only (theory-on and literal-on both start from "phase1"
      // and both add a "multi-batch", of K = 2 and K = 4), and a run's directory must not depend on which other
      // groups were asked for, or the same command with another --groups would not find its runs again.
      specs.push_back({fmt::format("{} ({}) seed {}", v.name, v.group, s),
                       (fs::path(o.out) / v.group / Slug(v.name) / fmt::format("seed{}", s)).string(), cfg});
    }
  }
  InstallStopSignalHandlers();
  const SweepResult sweep =
      RunSessions(specs, o.jobs, "ablate", o.quiet, ppo::WorldCommunicator(), o.rank_timeout);
  if (sweep.stopped) return ReportStoppedSweep(sweep, specs, "ablate", o.out);
  if (!sweep.root) return 0;  // under MPI only rank 0 writes the outputs
  const std::vector<SessionResult>& results = sweep.results;

  fs::create_directories(o.out);
  std::string csv =
      "group,variant,seeds,success_iqm,success_low,success_high,steps_iqm,steps_low,steps_high,"
         "optimality_iqm,optimality_low,optimality_high,study_steps_iqm,study_steps_low,study_steps_high,"
         "train_seconds_mean\n";
  std::string md = fmt::format(
      "gridppo ablate: {} variants x {} seeds, {} eval episodes per run and protocol; IQM [95% bootstrap CI]\n\n"
      "| variant | clean success | clean mean steps | optimality ratio (clean) | study mean steps | train time (s) |\n"
      "|---|---|---|---|---|---|\n",
      variants.size(), o.seeds, o.episodes);
  // A name two selected groups share ("phase1" of theory-on and of literal-on) gets its group in the markdown
  // table, which has no group column; the CSV has one.
  const auto shown = [&variants](const Variant& v) {
    const auto same = [&v](const Variant& w) { return w.name == v.name; };
    return std::count_if(variants.begin(), variants.end(), same) > 1 ? v.name + " (" + v.group + ")" : v.name;
  };
  for (size_t v = 0; v < variants.size(); ++v) {
    std::vector<double> succ, steps, opt, study_steps;
    double secs = 0;
    for (int s = 0; s < o.seeds; ++s) {
      const SessionResult& r = results[v * o.seeds + s];
      succ.push_back(100 * r.clean.success_rate);
      steps.push_back(r.clean.mean_steps);
      opt.push_back(r.clean.optimality_ratio);
      study_steps.push_back(r.study.mean_steps);
      secs += r.train_seconds / o.seeds;
    }
    const IntervalEstimate a = BootstrapIqm(succ), b = BootstrapIqm(steps), c = BootstrapIqm(opt),
                           d = BootstrapIqm(study_steps);
    csv += fmt::format(
        "{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.4f},{:.4f},{:.4f},{:.3f},{:.3f},{:.3f},{:.3f}\n",
        variants[v].group, variants[v].name, o.seeds, a.iqm, a.low, a.high, b.iqm, b.low, b.high, c.iqm, c.low,
        c.high, d.iqm, d.low, d.high, secs);
    md += fmt::format(
        "| {} | {:.1f}% [{:.1f}, {:.1f}] | {:.1f} [{:.1f}, {:.1f}] | {:.2f} [{:.2f}, {:.2f}] | {:.1f} [{:.1f}, {:.1f}] "
        "| {:.1f} |\n",
        shown(variants[v]), a.iqm, a.low, a.high, b.iqm, b.low, b.high, c.iqm, c.low, c.high, d.iqm, d.low, d.high,
        secs);
  }
  // Each file whole or not at all (the atomic writer); a failed write exits 2 naming it.
  outputs.Check();  // again: the runs took a while, and the user may have put a file there meanwhile
  outputs.Write("ablation.csv", csv);
  outputs.Write("ablation.md", md);
  std::cout << md;
  return 0;
}

}  // namespace

void RegisterAblate(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<AblateOptions>();
  CLI::App* cmd = app.add_subcommand("ablate", "Switch code-level optimizations and OPPO+ elements off/on one at a time");
  AddListOption(*cmd, "--groups", opts->groups,
                "Variant families: theory-off, theory-on, literal-off, vanilla-on, literal-on");
  opts->AddTo(*cmd, "Seeds per variant", "Deterministic eval episodes per run");
  cmd->footer(
      "Examples:\n"
      "  gridppo ablate\n"
      "  gridppo ablate --groups literal-off,vanilla-on,literal-on --seeds 5 --out runs/abl-literal");
  cmd->callback([opts, &exit_code] { exit_code = RunAblate(*opts); });
}

}  // namespace gridppo::tools
