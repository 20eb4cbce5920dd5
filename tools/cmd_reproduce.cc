// `gridppo reproduce`: phases x readings x seeds -> concurrent training sessions (both cores busy) -> evaluations ->
// the study's Figure 2 table with our figures beside the published ones -> results.md, results.json, results.csv.
// Interrupted (SIGINT/SIGTERM) it exits 130/143 with no results written; the same command again skips the complete
// runs and resumes the interrupted ones (tools/session_pool.h).
//
// Phases 3 and 4 come in three readings of the study's OPPO+ (README, "Three readings"): theory (the presets
// phase3/phase4), literal (phase3-literal/phase4-literal) and published (phase3-published/phase4-published). The
// theory reading also trains phase4-long, shown beside the study's phase 4.
//
// Precision (--precision, README "bf16 arithmetic"): auto, the default, trains in bf16 where that is faster
// (nn::FasterPrecision: AVX512_BF16 on AMD Zen 4 and Zen 5, which issue vdpbf16ps as often as an FMA) and in
// float32 (SB3's arithmetic) elsewhere; the table's first line and results.json say which ran. Over 10 seeds per
// phase the two give the same learning distributions as far as the seeds resolve.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "nn/precision.h"
#include "ppo/trainer.h"
#include "tools/commands.h"
#include "tools/list_flags.h"
#include "tools/name_flags.h"
#include "tools/numeric_flags.h"
#include "tools/config_options.h"
#include "tools/learning_curve.h"
#include "tools/plot.h"
#include "tools/session_pool.h"
#include "tools/stop_signal.h"
#include "tools/sweep_outputs.h"
#include "tools/train_session.h"

namespace gridppo::tools {
namespace fs = std::filesystem;
namespace {

// The study's Figure 2: training time (s), Avg. Reward Value, average steps to completion.
struct Published {
  double seconds, reward, steps;
};
const std::map<std::string, Published>& PublishedFigures() {
  static const std::map<std::string, Published> p = {{"phase1", {168.982, 8.112, 69.879}},
                                                     {"phase2", {453.678, 5.373, 19.825}},
                                                     {"phase3", {307.794, 5.771, 24.421}},
                                                     {"phase4", {319.393, 4.949, 21.606}}};
  return p;
}

// The base phase a row's preset belongs to ("phase4-long" -> "phase4"), for the published figures.
std::string BasePhase(const std::string& preset) { return preset.substr(0, preset.find('-')); }

const std::vector<std::string>& Readings() {
  static const std::vector<std::string> r = {"theory", "literal", "published"};
  return r;
}

struct ReproduceOptions : SweepOptions {
  ReproduceOptions() {
    seeds = 3;
    episodes = 5000;
    out = "runs/reproduce";
  }
  std::vector<std::string> phases{"phase1", "phase2", "phase3", "phase4"};
  std::string reading = "theory";
  bool long_run = true;
  std::string task;  // empty: each preset's own (RobotToExit)
  std::string precision = "auto";
};

// --precision -> the nn.precision every run gets: auto is the one that trains faster on this CPU.
std::string ResolvePrecision(const std::string& precision) {
  if (precision == "auto") return std::string(nn::ToString(nn::FasterPrecision()));
  if (precision == "float32" || precision == "bf16") return precision;
  throw std::invalid_argument(fmt::format("--precision must be one of auto, float32, bf16 (got \"{}\")", precision));
}

struct RunRow {
  std::string phase;
  int seed = 0;
  SessionResult r;
};

struct Stat {
  double mean = 0, sd = 0;
};
Stat MeanSd(const std::vector<double>& v) {
  Stat s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= v.size();
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(s.sd / (v.size() - 1)) : 0.0;
  return s;
}
std::string Fmt(const Stat& s, int prec) { return fmt::format("{:.{}f} ± {:.{}f}", s.mean, prec, s.sd, prec); }
// Median [min, max] over seeds: the learning targets are stated as the median and the worst seed.
std::string MedianRange(std::vector<double> v, int prec) {
  if (v.empty()) return "-";
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return fmt::format("{:.{}f} [{:.{}f}, {:.{}f}]", median, prec, v.front(), prec, v.back(), prec);
}

// reproduce.png: per phase, the seeds' progress.csv rows aligned by update (every seed of a phase logs at the same
// timesteps) -> mean line and min-max band, for ep_rew_mean and success_rate. A seed without a progress.csv (a run
// stopped before its first update) is left out.
void WriteReproduceFigure(const std::vector<std::string>& phases, int seeds, const fs::path& out) {
  Figure fig;
  fig.title = fmt::format("gridppo reproduce: learning curves, mean over {} seed{} (band: min-max over seeds)", seeds,
                          seeds == 1 ? "" : "s");
  fig.columns = 2;
  fig.panel_width = 760;
  fig.panel_height = 440;
  fig.panels.resize(2);  // both references stay valid
  Panel& reward = fig.panels[0];
  reward.title = "Return";
  reward.y_label = "rollout/ep_rew_mean";
  Panel& success = fig.panels[1];
  success.title = "Success";
  success.y_label = "rollout/success_rate";
  success.y_range = std::make_pair(0.0, 1.0);
  for (Panel* p : {&reward, &success}) p->x_label = "timesteps";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t k = 0; k < phases.size(); ++k) {
    std::vector<std::vector<std::vector<double>>> runs;  // [seed][column][row]
    for (int s = 1; s <= seeds; ++s) {
      const fs::path csv = out / phases[k] / fmt::format("seed{}", s) / "progress.csv";
      if (!fs::exists(csv)) continue;
      runs.push_back(ReadProgressColumns(
          csv.string(), {"time/total_timesteps", "rollout/ep_rew_mean", "rollout/success_rate"}));
    }
    if (runs.empty()) continue;
    size_t rows = runs[0][0].size();
    for (const auto& r : runs) rows = std::min(rows, r[0].size());
    const std::string label = fmt::format("{} ({} seed{})", phases[k], runs.size(), runs.size() == 1 ? "" : "s");
    for (int c = 1; c <= 2; ++c) {
      Series series{label, kPalette[k % kPaletteSize], {}, {}, {}, {}};
      for (size_t i = 0; i < rows; ++i) {
        double x = 0, sum = 0, lo = nan, hi = nan;
        int n = 0;
        for (const auto& r : runs) {
          x += r[0][i];
          const double v = r[c][i];
          if (!std::isfinite(v)) continue;
          sum += v, ++n;
          lo = n == 1 ? v : std::min(lo, v), hi = n == 1 ? v : std::max(hi, v);
        }
        series.x.push_back(x / runs.size());
        series.y.push_back(n ? sum / n : nan);
        series.lo.push_back(lo);
        series.hi.push_back(hi);
      }
      (c == 1 ? reward : success).series.push_back(std::move(series));
    }
  }
  WriteFigurePng(fig, (out / "reproduce.png").string());
}

int RunReproduce(const ReproduceOptions& o) {
  o.CheckSets("reproduce");
  // The table's files are replaced only where a sweep wrote them: a user's results.csv in --out is refused here,
  // before anything trains.
  SweepOutputs outputs(o.out, {"results.csv", "results.json", "results.md", "reproduce.png"});
  outputs.Check();
  const std::vector<std::string>& known = Readings();
  if (o.reading != "all" && std::find(known.begin(), known.end(), o.reading) == known.end()) {
    throw std::invalid_argument(
        fmt::format("--reading must be one of theory, literal, published, all (got \"{}\")", o.reading));
  }
  for (size_t i = 0; i < o.phases.size(); ++i) {
    if (std::find(o.phases.begin(), o.phases.begin() + i, o.phases[i]) != o.phases.begin() + i) {
      throw std::invalid_argument(fmt::format("--phases lists {} twice (each phase is trained once per seed)", o.phases[i]));
    }
  }
  const std::vector<std::string> readings = o.reading == "all" ? known : std::vector<std::string>{o.reading};
  // Phases 3 and 4 expand into one preset per reading; any other preset runs as it is.
  std::vector<std::string> phases;
  for (const std::string& phase : o.phases) {
    if (phase != "phase3" && phase != "phase4") {
      phases.push_back(phase);
      continue;
    }
    for (const std::string& r : readings) phases.push_back(r == "theory" ? phase : phase + "-" + r);
    if (phase == "phase4" && o.long_run && std::find(readings.begin(), readings.end(), "theory") != readings.end()) {
      phases.push_back("phase4-long");
    }
  }
  const std::string precision = ResolvePrecision(o.precision);
  std::string ran_precision = precision;  // what the runs' configs say after --set
  std::vector<RunRow> rows;
  std::vector<RunSpec> specs;
  for (const std::string& phase : phases) {
    for (int s = 1; s <= o.seeds; ++s) {
      // --task: the phase's hyperparameters on another task, with that task's own step limit (the phases set 400,
      // RobotToExit's), unless a --set after it says otherwise.
      std::vector<std::string> sets{"nn.precision=" + precision};  // before --set, which may say otherwise
      if (!o.task.empty()) sets.insert(sets.end(), {"env.task=" + o.task, "env.max_steps=0"});
      sets.insert(sets.end(), o.sets.begin(), o.sets.end());
      sets.push_back(fmt::format("run.seed={}", s));
      sets.push_back(fmt::format("run.eval_episodes={}", o.episodes));
      ppo::Config cfg = ppo::LoadConfig(phase, std::nullopt, sets);
      cfg.run.name = phase;
      ran_precision = std::string(nn::ToString(cfg.nn.precision));
      specs.push_back({fmt::format("{} seed {}", phase, s),
                       (fs::path(o.out) / phase / fmt::format("seed{}", s)).string(), cfg});
      rows.push_back({phase, s, {}});
    }
  }
  InstallStopSignalHandlers();
  const auto t0 = std::chrono::steady_clock::now();
  const SweepResult sweep =
      RunSessions(specs, o.jobs, "reproduce", o.quiet, ppo::WorldCommunicator(), o.rank_timeout);
  if (sweep.stopped) return ReportStoppedSweep(sweep, specs, "reproduce", o.out);
  if (!sweep.root) return 0;  // under MPI only rank 0 writes the outputs
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (size_t i = 0; i < rows.size(); ++i) rows[i].r = sweep.results[i];

  // Per-run CSV/JSON, then the per-phase table.
  fs::create_directories(o.out);
  nlohmann::json all = nlohmann::json::array();
  std::string csv =
      "phase,seed,train_seconds,timesteps,study_avg_reward,study_mean_steps,study_success_rate,"
         "clean_success_rate,clean_mean_steps,clean_mean_steps_success,optimality_ratio\n";
  for (const RunRow& row : rows) {
    const SessionResult& r = row.r;
    csv += fmt::format("{},{},{:.3f},{},{:.4f},{:.3f},{:.4f},{:.4f},{:.3f},{:.3f},{:.4f}\n", row.phase, row.seed,
                       r.train_seconds, r.timesteps, r.study.study_avg_reward, r.study.mean_steps,
                       r.study.success_rate, r.clean.success_rate, r.clean.mean_steps, r.clean.mean_steps_success,
                       r.clean.optimality_ratio);
    all.push_back({{"phase", row.phase},
                   {"seed", row.seed},
                   {"train_seconds", r.train_seconds},
                   {"timesteps", r.timesteps},
                   {"clean", nlohmann::json::parse(ppo::ToJson(r.clean))},
                   {"study", nlohmann::json::parse(ppo::ToJson(r.study))}});
  }
  // Each file whole or not at all (the atomic writer); a failed write exits 2 naming it.
  outputs.Check();  // again: the runs took a while, and the user may have put a file there meanwhile
  outputs.Write("results.csv", csv);
  outputs.Write("results.json",
                nlohmann::json({{"runs", all}, {"wall_seconds", wall}, {"precision", ran_precision}}).dump(2) + "\n");

  std::string table = fmt::format(
      "gridppo reproduce{}: {} runs ({} seeds per phase, {} eval episodes, {}), wall time {:.1f} s{}\n\n"
      "| phase | train time (s) | Avg. Reward Value (study protocol) | avg steps to completion (study protocol) "
      "| steps: median [min, max] | success (study) | success (clean, argmax) | clean success: median [min, max] "
      "| optimality ratio (clean) | published: time / reward / steps |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n",
      o.task.empty() ? std::string() : " on " + o.task, rows.size(), o.seeds, o.episodes,
      ran_precision == "bf16" ? "bf16 products, float32 sums" : "float32", wall,
      sweep.skipped + sweep.resumed > 0
          ? fmt::format(" ({} runs complete from an earlier reproduce, {} resumed; train times are each run's total)",
                        sweep.skipped, sweep.resumed)
          : std::string());
  for (const std::string& phase : phases) {
    std::vector<double> t, rew, steps, succ_s, succ_c, opt;
    for (const RunRow& row : rows) {
      if (row.phase != phase) continue;
      t.push_back(row.r.train_seconds);
      rew.push_back(row.r.study.study_avg_reward);
      steps.push_back(row.r.study.mean_steps);
      succ_s.push_back(100 * row.r.study.success_rate);
      succ_c.push_back(100 * row.r.clean.success_rate);
      opt.push_back(row.r.clean.optimality_ratio);
    }
    // The study's figures are RobotToExit's: no published column for another task.
    auto pub = o.task.empty() || o.task == "RobotToExit" ? PublishedFigures().find(BasePhase(phase))
                                                          : PublishedFigures().end();
    table += fmt::format("| {} | {} | {} | {} | {} | {}% | {}% | {} | {} | {} |\n", phase, Fmt(MeanSd(t), 2),
                         Fmt(MeanSd(rew), 3), Fmt(MeanSd(steps), 2), MedianRange(steps, 2), Fmt(MeanSd(succ_s), 1),
                         Fmt(MeanSd(succ_c), 1), MedianRange(succ_c, 1), Fmt(MeanSd(opt), 3),
                         pub == PublishedFigures().end()
                             ? std::string("-")
                             : fmt::format("{:.3f} s / {:.3f} / {:.3f}", pub->second.seconds, pub->second.reward,
                                           pub->second.steps));
  }
  outputs.Write("results.md", table);
  WriteReproduceFigure(phases, o.seeds, o.out);
  outputs.Record("reproduce.png");
  std::cout << table;
  return 0;
}

}  // namespace

void RegisterReproduce(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<ReproduceOptions>();
  CLI::App* cmd = app.add_subcommand("reproduce", "Train every phase for several seeds and print the study's table");
  AddListOption(*cmd, "--phases", opts->phases, "Phase presets to run");
  cmd->add_option("--reading", opts->reading,
                  "Reading of phases 3 and 4: theory (default), literal, published, or all side by side")
      ->capture_default_str();
  cmd->add_flag("--long,!--no-long", opts->long_run,
                "With the theory reading, also train phase4-long (1.2M steps); on unless --no-long");
  opts->AddTo(*cmd, "Seeds per phase (1..N)", "Evaluation episodes per run and protocol");
  cmd->add_option("--precision", opts->precision,
                  "Arithmetic of the network's products in every run: auto (bf16 where it is the faster, i.e. "
                  "AVX512_BF16 on AMD Zen 4 and Zen 5, else float32), float32 (SB3's), or bf16 (refused on a CPU without "
                  "AVX512_BF16)")
      ->capture_default_str();
  cmd->add_option("--task", opts->task,
                  "Run the phases on this Minigrid task (env.task: MiniGrid-Empty-8x8-v0, MiniGrid-FourRooms-v0, "
                  "MiniGrid-SimpleCrossingS9N1-v0, MiniGrid-LavaGapS7-v0, MiniGrid-DoorKey-8x8-v0, RobotToExit) with "
                  "the phases' hyperparameters and budgets and the task's own grid, view and step limit; the default "
                  "--out becomes runs/reproduce-TASK");
  cmd->footer(
      "Examples:\n"
      "  gridppo reproduce\n"
      "  gridppo reproduce --task MiniGrid-LavaGapS7-v0 --seeds 3\n"
      "  gridppo reproduce --phases phase1,phase2 --seeds 5 --out runs/p12\n"
      "  gridppo reproduce --reading all --seeds 5\n"
      "  gridppo reproduce --phases phase3,phase4 --reading published --seeds 6 --no-long\n"
      "  gridppo reproduce --precision float32");
  cmd->callback([opts, cmd, &exit_code] {
    if (cmd->count("--task") > 0 && opts->task.empty()) throw std::invalid_argument("--task must name a task (got \"\")");
    if (!opts->task.empty() && cmd->count("--out") == 0) opts->out = "runs/reproduce-" + opts->task;
    exit_code = RunReproduce(*opts);
  });
}

}  // namespace gridppo::tools
