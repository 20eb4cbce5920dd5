// `gridppo bench train`: a preset -> whole training runs without evaluation or files -> end-to-end env steps/s and
// the time split (rollout, GAE, update), the cores kept busy ((user + sys CPU) / wall, 0..threads) and the mean policy
// lag, median over repeats, then one JSON line. --compare-threads N times the same config on N threads too, in
// alternating runs of the same invocation, and prints the speedup of the total and of the update. A probe of the
// host before and after (host_scaling.h) prints what a second thread added to pure compute in the same minutes.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ppo/learner.h"
#include "tools/commands.h"
#include "tools/config_options.h"
#include "tools/host_scaling.h"
#include "tools/numeric_flags.h"
#include "tools/process_usage.h"
#include "tools/progress_bar.h"

namespace gridppo::tools {
namespace {

struct BenchTrainOptions {
  ConfigOptions config;
  int repeats = 3;
  int64_t max_updates = 0;  // 0: the preset's whole budget
  int compare_threads = 0;  // 0: off; else also time run.threads = N, alternating
  bool quiet = false;
};

struct Sample {
  double total = 0;
  ppo::TimeSplit split;
  int64_t steps = 0;
  double cpu_utilization = 0;
  double policy_lag_mean = 0;
  long rss_kib = 0;  // the resident set at the end of the run, the learner alive
  double sps() const { return total > 0 ? steps / total : 0; }
};

// One whole timed run of `cfg` on cfg.run.threads threads.
Sample TimeRun(const ppo::Config& cfg, int64_t max_updates, const std::string& title, bool quiet) {
  ThreadLimit threads(cfg.run.threads);
  ppo::Learner learner(cfg);
  const int64_t updates = max_updates > 0 ? std::min(max_updates, learner.num_updates()) : learner.num_updates();
  ProgressBar bar(title, updates, "updates", quiet);
  const double cpu0 = ProcessCpuSeconds();
  const auto t0 = std::chrono::steady_clock::now();
  double lag_sum = 0;
  while (learner.update() < updates) {
    learner.RunUpdate();
    lag_sum += learner.diagnostics().at("train/policy_lag_mean");
    bar.Update(learner.update());
  }
  Sample s;
  s.total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.cpu_utilization = s.total > 0 ? (ProcessCpuSeconds() - cpu0) / s.total : 0;
  s.policy_lag_mean = updates > 0 ? lag_sum / static_cast<double>(updates) : 0;
  s.split = learner.time_split();
  s.steps = learner.num_timesteps();
  s.rss_kib = CurrentRssKiB();
  bar.Finish(fmt::format("{:.0f} steps/s", s.sps()));
  return s;
}

// The largest resident set at the end of any run (the probe's buffers are freed by then; the peak counts them).
long RssOfRuns(const std::vector<Sample>& a, const std::vector<Sample>& b) {
  long rss = 0;
  for (const auto* v : {&a, &b}) {
    for (const Sample& s : *v) rss = std::max(rss, s.rss_kib);
  }
  return rss;
}

// The median run by throughput (the middle one; repeats are few and odd by default).
Sample Median(std::vector<Sample> samples) {
  std::sort(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) { return a.sps() < b.sps(); });
  return samples[samples.size() / 2];
}

// The median of one component over the runs (the update's own median, not the one of the median run).
double MedianOf(const std::vector<Sample>& samples, double (*get)(const Sample&)) {
  std::vector<double> v;
  for (const Sample& s : samples) v.push_back(get(s));
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string ThreadsText(int threads) { return threads > 0 ? std::to_string(threads) : "all"; }

void RunBenchTrain(const BenchTrainOptions& o) {
  if (o.repeats < 1) throw std::invalid_argument(fmt::format("--repeats must be >= 1 (got {})", o.repeats));
  const ppo::Config cfg = o.config.Load();
  ppo::Config other = cfg;
  other.run.threads = o.compare_threads;
  std::vector<Sample> samples, other_samples;
  const engine::HostScaling host_before = ProbeHost();
  for (int r = 0; r < o.repeats; ++r) {
    const auto title = [&](const ppo::Config& c) {
      return fmt::format("bench train {} {} threads ({}/{})", cfg.run.name, ThreadsText(c.run.threads), r + 1,
                         o.repeats);
    };
    // Alternating which goes first spreads a drift of the host's load over both.
    const bool other_first = o.compare_threads > 0 && r % 2 == 1;
    if (other_first) other_samples.push_back(TimeRun(other, o.max_updates, title(other), o.quiet));
    samples.push_back(TimeRun(cfg, o.max_updates, title(cfg), o.quiet));
    if (o.compare_threads > 0 && !other_first) {
      other_samples.push_back(TimeRun(other, o.max_updates, title(other), o.quiet));
    }
  }
  const engine::HostScaling host_after = ProbeHost();
  const Sample m = Median(samples);
  std::cout << fmt::format(
      "bench train {}: {} timesteps, median of {}: {:.0f} env steps/s, total {:.3f} s "
      "(rollout {:.3f} s, GAE {:.4f} s, update {:.3f} s), {:.2f} cores busy, mean policy lag {:.2f}\n",
      cfg.run.name, m.steps, samples.size(), m.sps(), m.total, m.split.rollout, m.split.gae, m.split.update,
      m.cpu_utilization, m.policy_lag_mean);
  nlohmann::json j = {{"preset", cfg.run.name},      {"mode", cfg.run.mode == ppo::RunMode::kSync ? "sync" : "async"},
                      {"env_steps_per_s", m.sps()},  {"timesteps", m.steps},
                      {"total_s", m.total},          {"rollout_s", m.split.rollout},
                      {"gae_s", m.split.gae},        {"update_s", m.split.update},
                      {"repeats", samples.size()},   {"n_envs", cfg.env.n_envs},
                      {"threads", cfg.run.threads},  {"shards", cfg.ppo.shards},
                      {"cpu_utilization", m.cpu_utilization},
                      {"policy_lag_mean", m.policy_lag_mean},
                      {"rss_kib", RssOfRuns(samples, other_samples)},
                      {"peak_rss_kib", PeakRssKiB()}};
  if (o.compare_threads > 0) {
    const Sample c = Median(other_samples);
    const auto total = [](const Sample& s) { return s.total; };
    const auto update = [](const Sample& s) { return s.split.update; };
    const double total_ratio = MedianOf(other_samples, total) / MedianOf(samples, total);
    const double update_ratio = MedianOf(other_samples, update) / MedianOf(samples, update);
    std::cout << fmt::format(
        "  on {} threads: total {:.3f} s (rollout {:.3f} s, update {:.3f} s), {:.2f} cores busy; median total "
        "{:.3f} s vs {:.3f} s, update {:.3f} s vs {:.3f} s: {:.2f}x total, {:.2f}x update on {} threads\n",
        o.compare_threads, c.total, c.split.rollout, c.split.update, c.cpu_utilization, MedianOf(other_samples, total),
        MedianOf(samples, total), MedianOf(other_samples, update), MedianOf(samples, update), total_ratio,
        update_ratio, ThreadsText(cfg.run.threads));
    j["compare"] = {{"threads", o.compare_threads},
                    {"total_s", MedianOf(other_samples, total)},
                    {"update_s", MedianOf(other_samples, update)},
                    {"median_total_s", MedianOf(samples, total)},
                    {"median_update_s", MedianOf(samples, update)},
                    {"total_speedup", total_ratio},
                    {"update_speedup", update_ratio}};
  }
  PrintHostLine(host_before, host_after);
  j["host"] = HostJson(host_before, host_after);
  std::cout << j.dump() << "\n";
}

}  // namespace

void RegisterBenchTrain(CLI::App& app) {
  CLI::App* bench = app.get_subcommand("bench");
  auto opts = std::make_shared<BenchTrainOptions>();
  CLI::App* cmd = bench->add_subcommand("train", "End-to-end training throughput of a preset");
  opts->config.AddTo(*cmd);
  cmd->add_option("--repeats", opts->repeats, "Whole runs to time; the median is reported")
      ->capture_default_str()
      ->check(IntegerIn(1, 1000));
  cmd->add_option("--updates", opts->max_updates, "Stop after this many updates (default: the whole budget)")
      ->check(IntegerIn(1, std::numeric_limits<int64_t>::max()));
  cmd->add_option("--compare-threads", opts->compare_threads,
                  "Also time every repeat on N threads (alternating with run.threads) and print the speedups")
      ->check(IntegerIn(1, ppo::kMaxThreads));
  cmd->add_flag("--quiet", opts->quiet, "No progress output");
  cmd->footer(
      "Examples:\n"
      "  gridppo bench train --preset phase1\n"
      "  gridppo bench train --preset phase3 --repeats 5\n"
      "  gridppo bench train --preset phase1 --set ppo.shards=2 --threads 2 --compare-threads 1 --repeats 5\n"
      "  gridppo bench train --preset phase1 --set env.n_envs=4096 --set ppo.n_steps=32 --set ppo.n_epochs=1 "
      "--set ppo.batch_size=4096 --updates 50");
  cmd->callback([opts] { RunBenchTrain(*opts); });
}

}  // namespace gridppo::tools
