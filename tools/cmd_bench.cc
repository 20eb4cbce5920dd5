// `gridppo bench env`: N envs, T threads -> per step, each fixed env block draws its random actions (all 7) and
// is stepped with obs written and auto-reset -> env steps/s per repeat -> median of the repeats, ns/step, JSON line.
// --steps-per-join K lets each block take K steps on its own between two joins of the workers (the async pool's
// way; sync mode joins after every step because VecNormalize needs every env's obs), which shows what the fork-join
// per vector step costs. A probe of the host before and after (host_scaling.h) prints what a second thread added to
// pure compute in the same minutes, since a shared host's two-thread ceiling moves between runs. --compare-threads N
// times the same env on N threads too, in alternating repeats, for a thread ratio from one run.
#include <Random123/philox.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/actions.h"
#include "engine/batched_env.h"
#include "engine/rng_domains.h"
#include "engine/task.h"
#include "engine/worker_team.h"
#include "ppo/config.h"
#include "tools/commands.h"
#include "tools/list_flags.h"
#include "tools/host_scaling.h"
#include "tools/numeric_flags.h"
#include "tools/process_usage.h"

namespace gridppo::tools {
namespace {

struct BenchEnvOptions {
  int envs = 4096;
  int threads = 1;
  double seconds = 1.0;
  int repeats = 5;
  int block_size = engine::BatchedEnv::kDefaultBlockSize;
  int steps_per_join = 1;
  std::string join = "team";  // who runs the blocks of a vector step: "team" (engine::WorkerTeam) or "tbb"
  uint64_t seed = 1;
  engine::EnvConfig env;
  bool occluded = false;
  std::string task = "RobotToExit";
  std::vector<std::string> sets;  // env.KEY=VALUE, as train's --set, applied after the flags
  int compare_threads = 0;        // 0: off; else the same env is also timed on this many threads, alternating
  bool suite = false;             // every task id (or `tasks`), each on `threads` and `compare_threads` (default 2)
  std::vector<std::string> tasks;
};

// Uniform actions in 0..6 for envs [begin, end) at step t: one Philox draw seeds a splitmix64 walk per block.
void FillActions(uint64_t seed, uint64_t t, int begin, int end, uint8_t* actions) {
  r123::Philox4x64 rng;
  uint64_t s = rng({{engine::kRngBenchActions, t, static_cast<uint64_t>(begin), 0}}, {{seed, 0}})[0];
  for (int e = begin; e < end; e += 2) {
    s += 0x9e3779b97f4a7c15ull;
    uint64_t z = s;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    actions[e] = static_cast<uint8_t>(((z & 0xffffffffu) * engine::kNumActions) >> 32);
    if (e + 1 < end) actions[e + 1] = static_cast<uint8_t>(((z >> 32) * engine::kNumActions) >> 32);
  }
}

// What one env configuration measured: each side's repeats (env steps per wall second, per CPU second, and CPU
// seconds per wall second) and the env's footprint.
struct SideFigures {
  int threads = 0;
  std::vector<double> rates, cpu_rates, utilization;
};
struct EnvMeasurement {
  SideFigures main, other;  // other.threads == 0 without a comparison
  size_t memory = 0;
  long episodes = 0;
  long rss_kib = 0;
};

double MedianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Steps n_envs envs of config c with random actions for `repeats` timed runs of `seconds` on `threads` threads and,
// when other_threads > 0, on that many too, alternating which side goes first. verbose prints each repeat.
EnvMeasurement MeasureEnv(const BenchEnvOptions& o, const engine::EnvConfig& c, int n_envs, int threads,
                          int other_threads, bool verbose) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<size_t>(std::max(threads, other_threads)));
  // One side per thread count: its arena, its worker team (kept across repeats, so no repeat pays for a new team)
  // and its figures. Both step the same env, whose results do not depend on the thread count.
  struct Side {
    explicit Side(int n) : arena(n) { figures.threads = n; }
    tbb::task_arena arena;
    std::unique_ptr<engine::WorkerTeam> team;
    SideFigures figures;
  };
  Side main_side(threads);
  std::unique_ptr<Side> other_side = other_threads > 0 ? std::make_unique<Side>(other_threads) : nullptr;
  std::unique_ptr<engine::BatchedEnv> env;
  main_side.arena.execute([&] { env = std::make_unique<engine::BatchedEnv>(c, n_envs, o.seed, o.block_size); });
  EnvMeasurement m;
  m.memory = env->MemoryBytes();
  engine::EnvColumn<uint8_t> actions(static_cast<size_t>(n_envs));  // its own cache lines, as the env's columns
  const engine::StepOutputs out = env->outputs();
  const int n = n_envs, bs = o.block_size, blocks = (n + bs - 1) / bs;
  uint64_t t = 0;
  const auto block = [&](int b) {
    const int begin = b * bs, end = std::min(n, begin + bs);
    for (int k = 0; k < o.steps_per_join; ++k) {
      FillActions(o.seed, t + static_cast<uint64_t>(k), begin, end, actions.data());
      env->StepBlock(begin, end, actions.data(), out);
    }
  };
  // BatchedEnv::Step's way (the side's team) or, for the comparison, a TBB fork and join per vector step.
  const bool on_team = o.join == "team";
  auto step = [&](Side& side) {
    if (on_team) {
      engine::RunOnTeam(side.team, blocks, block);
    } else {
      tbb::parallel_for(
          tbb::blocked_range<int>(0, blocks, 1),
          [&](const tbb::blocked_range<int>& r) {
            for (int b = r.begin(); b < r.end(); ++b) block(b);
          },
          tbb::simple_partitioner());
    }
    t += static_cast<uint64_t>(o.steps_per_join);
  };
  using Clock = std::chrono::steady_clock;
  // Steps for `seconds` in the side's arena; records env steps per wall second, per CPU second, and CPU seconds per
  // wall second, which shows when other processes hold the cores (utilization well below the thread count).
  auto run_for = [&](Side& side, double seconds, bool record) {
    side.arena.execute([&] {
      const auto start = Clock::now();
      const double cpu_start = ProcessCpuSeconds();
      long steps = 0;
      double elapsed = 0;
      do {
        for (int k = 0; k < 16; ++k) step(side);
        steps += 16L * o.steps_per_join;
        elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      } while (elapsed < seconds);
      const double cpu = ProcessCpuSeconds() - cpu_start;
      if (!record) return;
      SideFigures& f = side.figures;
      f.cpu_rates.push_back(static_cast<double>(steps) * n / cpu);
      f.utilization.push_back(cpu / elapsed);
      f.rates.push_back(static_cast<double>(steps) * n / elapsed);
      if (verbose) {
        fmt::print("repeat {} on {} threads: {:.2f} M env steps/s  ({:.2f} M per CPU second, {:.2f} cores busy)\n",
                   f.rates.size(), f.threads, f.rates.back() / 1e6, f.cpu_rates.back() / 1e6, f.utilization.back());
      }
    });
  };
  // Warms caches and each side's workers.
  run_for(main_side, std::min(0.3, o.seconds), false);
  if (other_side) run_for(*other_side, std::min(0.3, o.seconds), false);
  for (int r = 0; r < o.repeats; ++r) {
    // Alternating which side goes first spreads a drift of the host's load over both.
    const bool other_first = other_side && r % 2 == 1;
    if (other_first) run_for(*other_side, o.seconds, true);
    run_for(main_side, o.seconds, true);
    if (other_side && !other_first) run_for(*other_side, o.seconds, true);
  }
  for (int e = 0; e < n; ++e) m.episodes += static_cast<long>(env->episode_index(e));
  m.rss_kib = CurrentRssKiB();  // with the env alive
  m.main = std::move(main_side.figures);
  if (other_side) m.other = std::move(other_side->figures);
  return m;
}

// The options' env: --task, --occluded and --wall-prob, then --set's overrides; and the env count.
std::pair<engine::EnvConfig, int> BenchConfig(const BenchEnvOptions& o, const std::string& task_name) {
  engine::EnvConfig c = o.env;
  c.see_through_walls = !o.occluded;
  const auto task = engine::TaskFromName(task_name);
  if (!task) throw std::invalid_argument(fmt::format("--task: unknown task id '{}'", task_name));
  c.task = *task;
  int n_envs = o.envs;
  if (!o.sets.empty()) {
    // The training config's own parser, so a key, its range and its message are train's.
    ppo::Config cfg;
    static_cast<engine::EnvConfig&>(cfg.env) = c;
    cfg.env.n_envs = n_envs;
    for (const std::string& s : o.sets) {
      if (!s.starts_with("env.")) {
        throw std::invalid_argument(fmt::format("--set {}: bench env takes env.* keys only", s));
      }
      ppo::ApplyOverride(cfg, s);
    }
    c = cfg.env;
    n_envs = cfg.env.n_envs;
  }
  return {c.Resolved(), n_envs};  // a Minigrid task's own occlusion, so the output reports the mode that ran
}

void RunBenchEnv(const BenchEnvOptions& o) {
  const auto [c, n_envs] = BenchConfig(o, o.task);
  // --threads is bounded by its flag check; 0 takes every core, as run.threads does.
  const int threads = o.threads > 0 ? o.threads : tbb::info::default_concurrency();
  const engine::HostScaling host_before = ProbeHost();
  const EnvMeasurement m = MeasureEnv(o, c, n_envs, threads, o.compare_threads, true);
  const engine::HostScaling host_after = ProbeHost();
  const double median = MedianOf(m.main.rates);
  const double ns = 1e9 / median;
  fmt::print("steps/s (median of {}): {:.0f}  ({:.2f} M)   ns/step: {:.3f}   envs {}  threads {}\n", o.repeats, median,
             median / 1e6, ns, n_envs, threads);
  double other_median = 0;
  if (m.other.threads > 0) {
    other_median = MedianOf(m.other.rates);
    fmt::print("  on {} threads: {:.2f} M steps/s (median of {}); {} threads / {} threads: {:.2f}x (medians of the "
               "same alternating repeats)\n",
               m.other.threads, other_median / 1e6, o.repeats, threads, m.other.threads, median / other_median);
  }
  fmt::print("state + outputs: {:.2f} MiB   RSS after the timed runs: {:.2f} MiB (peak {:.2f} MiB, with the host "
             "probe's 8 MiB)   episodes finished: {}\n",
             m.memory / 1048576.0, m.rss_kib / 1024.0, PeakRssKiB() / 1024.0, m.episodes);
  PrintHostLine(host_before, host_after);
  nlohmann::ordered_json j;
  j["steps_per_s"] = median;
  j["ns_per_step"] = ns;
  j["envs"] = n_envs;
  j["threads"] = threads;
  j["block_size"] = o.block_size;
  j["steps_per_join"] = o.steps_per_join;
  j["join"] = o.join;
  j["repeats"] = m.main.rates;
  j["see_through_walls"] = c.see_through_walls;
  j["task"] = std::string(engine::TaskName(c.task));
  j["state_bytes"] = m.memory;
  j["rss_kib"] = m.rss_kib;
  j["peak_rss_kib"] = PeakRssKiB();
  j["steps_per_cpu_s"] = MedianOf(m.main.cpu_rates);
  j["cores_busy"] = MedianOf(m.main.utilization);
  if (m.other.threads > 0) {
    j["compare"] = {{"threads", m.other.threads},
                    {"steps_per_s", other_median},
                    {"repeats", m.other.rates},
                    {"steps_per_cpu_s", MedianOf(m.other.cpu_rates)},
                    {"cores_busy", MedianOf(m.other.utilization)},
                    {"speedup", median / other_median}};
  }
  j["host"] = HostJson(host_before, host_after);
  fmt::print("{}\n", j.dump());
}

// --suite: every task id (or --tasks' list), each on --threads and on --compare-threads threads in alternating
// repeats: one table row per id, then one JSON line with every row.
void RunBenchSuite(const BenchEnvOptions& o) {
  std::vector<std::string> ids = o.tasks;
  if (ids.empty()) {
    for (const engine::TaskSpec& spec : engine::kTaskSpecs) ids.emplace_back(spec.name);
  }
  const int threads = o.threads > 0 ? o.threads : tbb::info::default_concurrency();
  const int other = o.compare_threads > 0 ? o.compare_threads : 2;
  const engine::HostScaling host_before = ProbeHost();
  fmt::print("| task | {} thread{} (M steps/s) | {} threads (M steps/s) | {} / {} | bytes per env | episodes |\n",
             threads, threads == 1 ? "" : "s", other, other, threads);
  fmt::print("|---|---|---|---|---|---|\n");
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const std::string& id : ids) {
    const auto [c, n_envs] = BenchConfig(o, id);
    const EnvMeasurement m = MeasureEnv(o, c, n_envs, threads, other, false);
    const double a = MedianOf(m.main.rates), b = MedianOf(m.other.rates);
    const double per_env = static_cast<double>(m.memory) / n_envs;
    fmt::print("| {} | {:.2f} | {:.2f} | {:.2f}x | {:.0f} | {} |\n", id, a / 1e6, b / 1e6, b / a, per_env, m.episodes);
    std::fflush(stdout);
    rows.push_back({{"task", id},
                    {"threads", threads},
                    {"steps_per_s", a},
                    {"compare_threads", other},
                    {"compare_steps_per_s", b},
                    {"speedup", b / a},
                    {"bytes_per_env", per_env},
                    {"episodes", m.episodes}});
  }
  const engine::HostScaling host_after = ProbeHost();
  PrintHostLine(host_before, host_after);
  nlohmann::ordered_json j;
  j["suite"] = std::move(rows);
  j["envs"] = o.envs;
  j["seconds"] = o.seconds;
  j["repeats"] = o.repeats;
  j["host"] = HostJson(host_before, host_after);
  fmt::print("{}\n", j.dump());
}

}  // namespace

void RegisterBench(CLI::App& app) {
  CLI::App* bench =
      app.add_subcommand("bench", "Benchmarks: env steps/s (bench env), training throughput (bench train)");
  bench->require_subcommand(1);
  bench->footer("Example:\n  gridppo bench env --envs 4096 --threads 2 --seconds 1");
  auto o = std::make_shared<BenchEnvOptions>();
  CLI::App* env = bench->add_subcommand("env", "Env steps/s with random actions, obs written and auto-reset");
  constexpr int kMaxEnvs = engine::BatchedEnv::kMaxEnvs;
  env->add_option("--envs", o->envs, "Number of envs")->capture_default_str()->check(IntegerIn(1, kMaxEnvs));
  env->add_option("--threads", o->threads, "Worker threads (0 = all cores)")
      ->capture_default_str()
      ->check(IntegerIn(0, ppo::kMaxThreads));
  env->add_option("--seconds", o->seconds, "Duration of each repeat in seconds")
      ->capture_default_str()
      ->check(FiniteAbove(0, 3600));
  env->add_option("--repeats", o->repeats, "Timed repeats; the median is reported")
      ->capture_default_str()
      ->check(IntegerIn(1, 1000));
  env->add_option("--block-size", o->block_size, "Envs per block (one index of the parallel loop)")
      ->capture_default_str()
      ->check(IntegerIn(1, kMaxEnvs));
  env->add_option("--steps-per-join", o->steps_per_join,
                  "Steps each block takes between two joins of the workers (1: a join per vector step, as sync "
                  "training does)")
      ->capture_default_str()
      ->check(IntegerIn(1, 1 << 20));
  env->add_option("--join", o->join,
                  "Who runs a vector step's blocks: team (the env's worker team that stays awake between steps, as "
                  "BatchedEnv::Step) or tbb (a TBB fork and join per step)")
      ->capture_default_str()
      ->check(CLI::IsMember({"team", "tbb"}));
  env->add_option("--compare-threads", o->compare_threads,
                  "Also time the same env on N threads, in alternating repeats, and print the ratio of the medians "
                  "(0: off)")
      ->capture_default_str()
      ->check(IntegerIn(0, ppo::kMaxThreads));
  env->add_option("--seed", o->seed, "Layout and action seed")->capture_default_str()->check(UnsignedUpTo());
  env->add_option("--wall-prob", o->env.wall_prob, "Wall probability of an inner cell")
      ->capture_default_str()
      ->check(FiniteIn(0, 1));
  env->add_flag("--occluded", o->occluded, "see_through_walls=false (Minigrid's process_vis occlusion)");
  env->add_option("--task", o->task, "Task id (env.task): RobotToExit or a Minigrid id such as MiniGrid-FourRooms-v0")
      ->capture_default_str();
  env->add_option("--set", o->sets,
                  "env.KEY=VALUE override after the flags, as train's --set (repeatable), e.g. --set "
                  "env.task=MiniGrid-FourRooms-v0");
  env->add_flag("--suite", o->suite,
                "Every task id (or those of --tasks), each on --threads and on --compare-threads (default 2) threads "
                "in alternating repeats: one table row per id");
  AddListOption(*env, "--tasks", o->tasks, "With --suite: these task ids only (comma-separated)");
  env->footer(
      "Prints each repeat, the median steps/s and ns/step, the host probe's FMA rates, then one JSON line with\n"
      "steps_per_s, ns_per_step, envs, threads, host (and compare, with --compare-threads).\n\nExamples:\n"
      "  gridppo bench env --envs 4096 --threads 1 --seconds 1\n"
      "  gridppo bench env --envs 4096 --threads 2 --compare-threads 1\n"
      "  gridppo bench env --suite --seconds 0.3 --repeats 3");
  env->callback([o] {
    if (!o->tasks.empty() && !o->suite) throw std::invalid_argument("--tasks lists the ids of --suite");
    for (const std::string& id : o->tasks) {
      if (!engine::TaskFromName(id)) throw std::invalid_argument(fmt::format("--tasks: unknown task id '{}'", id));
    }
    o->suite ? RunBenchSuite(*o) : RunBenchEnv(*o);
  });
}

}  // namespace gridppo::tools
