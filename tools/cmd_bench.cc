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

void RunBenchEnv(const BenchEnvOptions& o) {
  engine::EnvConfig c = o.env;
  c.see_through_walls = !o.occluded;
  const auto task = engine::TaskFromName(o.task);
  if (!task) throw std::invalid_argument(fmt::format("--task: unknown task id '{}'", o.task));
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
  c = c.Resolved();  // a Minigrid task's own occlusion, so the JSON line reports the mode that ran
  // --threads is bounded by its flag check; 0 takes every core, as run.threads does.
  const int threads = o.threads > 0 ? o.threads : tbb::info::default_concurrency();
  const int other_threads = o.compare_threads;  // 0: no comparison
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<size_t>(std::max(threads, other_threads)));
  // One side per thread count: its arena, its worker team (kept across repeats, so no repeat pays for a new team)
  // and its figures. Both step the same env, whose results do not depend on the thread count.
  struct Side {
    explicit Side(int n) : threads(n), arena(n) {}
    int threads;
    tbb::task_arena arena;
    std::unique_ptr<engine::WorkerTeam> team;
    std::vector<double> rates, cpu_rates, utilization;
  };
  Side main_side(threads);
  std::unique_ptr<Side> other_side = other_threads > 0 ? std::make_unique<Side>(other_threads) : nullptr;
  const engine::HostScaling host_before = ProbeHost();
  std::unique_ptr<engine::BatchedEnv> env;
  main_side.arena.execute([&] { env = std::make_unique<engine::BatchedEnv>(c, n_envs, o.seed, o.block_size); });
  const size_t memory = env->MemoryBytes();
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
      side.cpu_rates.push_back(static_cast<double>(steps) * n / cpu);
      side.utilization.push_back(cpu / elapsed);
      side.rates.push_back(static_cast<double>(steps) * n / elapsed);
      fmt::print("repeat {} on {} threads: {:.2f} M env steps/s  ({:.2f} M per CPU second, {:.2f} cores busy)\n",
                 side.rates.size(), side.threads, side.rates.back() / 1e6, side.cpu_rates.back() / 1e6,
                 side.utilization.back());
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
  long episodes = 0;
  for (int e = 0; e < n; ++e) episodes += static_cast<long>(env->episode_index(e));
  const long rss_kib = CurrentRssKiB();  // with the env alive, and the probe's buffers long freed
  const engine::HostScaling host_after = ProbeHost();
  auto median_of = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double median = median_of(main_side.rates);
  const double ns = 1e9 / median;
  fmt::print("steps/s (median of {}): {:.0f}  ({:.2f} M)   ns/step: {:.3f}   envs {}  threads {}\n", o.repeats, median,
             median / 1e6, ns, n_envs, threads);
  double other_median = 0;
  if (other_side) {
    other_median = median_of(other_side->rates);
    fmt::print("  on {} threads: {:.2f} M steps/s (median of {}); {} threads / {} threads: {:.2f}x (medians of the "
               "same alternating repeats)\n",
               other_threads, other_median / 1e6, o.repeats, threads, other_threads, median / other_median);
  }
  fmt::print("state + outputs: {:.2f} MiB   RSS after the timed runs: {:.2f} MiB (peak {:.2f} MiB, with the host "
             "probe's 8 MiB)   episodes finished: {}\n",
             memory / 1048576.0, rss_kib / 1024.0, PeakRssKiB() / 1024.0, episodes);
  PrintHostLine(host_before, host_after);
  nlohmann::ordered_json j;
  j["steps_per_s"] = median;
  j["ns_per_step"] = ns;
  j["envs"] = n_envs;
  j["threads"] = threads;
  j["block_size"] = o.block_size;
  j["steps_per_join"] = o.steps_per_join;
  j["join"] = o.join;
  j["repeats"] = main_side.rates;
  j["see_through_walls"] = c.see_through_walls;
  j["task"] = std::string(engine::TaskName(c.task));
  j["state_bytes"] = memory;
  j["rss_kib"] = rss_kib;
  j["peak_rss_kib"] = PeakRssKiB();
  j["steps_per_cpu_s"] = median_of(main_side.cpu_rates);
  j["cores_busy"] = median_of(main_side.utilization);
  if (other_side) {
    j["compare"] = {{"threads", other_threads},
                    {"steps_per_s", other_median},
                    {"repeats", other_side->rates},
                    {"steps_per_cpu_s", median_of(other_side->cpu_rates)},
                    {"cores_busy", median_of(other_side->utilization)},
                    {"speedup", median / other_median}};
  }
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
  env->footer(
      "Prints each repeat, the median steps/s and ns/step, the host probe's FMA rates, then one JSON line with\n"
      "steps_per_s, ns_per_step, envs, threads, host (and compare, with --compare-threads).\n\nExamples:\n"
      "  gridppo bench env --envs 4096 --threads 1 --seconds 1\n"
      "  gridppo bench env --envs 4096 --threads 2 --compare-threads 1");
  env->callback([o] { RunBenchEnv(*o); });
}

}  // namespace gridppo::tools
