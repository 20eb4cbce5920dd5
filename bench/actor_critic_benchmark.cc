// Measures nn/actor_critic.h: training forward+backward of the policy+value pair (GFLOP/s, counting 2*m*n*k per
// GEMM), inference forward (samples/s; batch 1 is the rollout's per-step cost at n_envs = 1), the per-minibatch
// optimizer work (global-norm clip and Adam step over all parameters), and Eigen's single-thread 512x512 SGEMM as
// this machine's reference rate. The forward+backward and inference cases run in both precisions (the second
// argument: 0 float32, 1 bf16, nn/precision.h) in the same run, so their ratio is measured under the same load.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <string>

#include "nn/actor_critic.h"
#include "nn/adam.h"
#include "nn/clip_grad_norm.h"
#include "nn/input_rows.h"
#include "nn/precision.h"
#include "random_matrix.h"

namespace gridppo::nn {
namespace {

using bench::RandomMatrix;

// Sum of m*n*k over the GEMMs of one forward+backward at batch 1: every layer's forward product and dW product,
// plus dX for every layer except the first of each trunk (its input is the observation).
double MnkPerSample(const ActorCriticConfig& c) {
  double fwd = 0, dx = 0;
  auto chain = [&](const std::vector<int>& widths, int in) {
    int prev = in;
    for (std::size_t i = 0; i < widths.size(); ++i) {
      fwd += static_cast<double>(prev) * widths[i];
      if (i > 0) dx += static_cast<double>(prev) * widths[i];
      prev = widths[i];
    }
    return prev;
  };
  const int pi = chain(c.pi_widths, c.obs_dim);
  const int vf = c.shared_trunk ? pi : chain(c.vf_widths, c.obs_dim);
  fwd += static_cast<double>(pi) * c.n_actions + vf;
  dx += static_cast<double>(pi) * c.n_actions + vf;
  return fwd + fwd + dx;  // forward, dW, dX
}

// The rows the study's obs hold at zero in every sample: the state channel of every cell, and the colour of the
// agent's own cell (nn/input_rows.h).
void ZeroTheStudysDeadRows(Matrix& obs) {
  for (Eigen::Index i = 2; i < obs.rows(); i += 3) obs.row(i).setZero();
  obs.row(3 * (6 * 7 + 3) + 1).setZero();
}

// range(1) -> the network's precision; false (with the benchmark marked skipped) where this CPU cannot run it.
bool PickPrecision(benchmark::State& state, ActorCriticConfig& cfg) {
  cfg.precision = state.range(1) == 1 ? Precision::kBf16 : Precision::kFloat32;
  state.SetLabel(std::string(ToString(cfg.precision)));
  if (cfg.precision == Precision::kBf16 && !CpuHasBf16()) {
    state.SkipWithError("this CPU lacks AVX512_BF16");
    return false;
  }
  return true;
}

void BM_EigenSgemm(benchmark::State& state) {
  const auto n = static_cast<Eigen::Index>(state.range(0));
  const Matrix a = RandomMatrix(n, n, 1), b = RandomMatrix(n, n, 2);
  Matrix c(n, n);
  for (auto _ : state) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * static_cast<double>(n) * n * n * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_EigenSgemm)->Arg(512);

// Times net's member Forward + Backward on obs (its columns are the batch), GFLOP/s counted for the full network.
void TimePasses(benchmark::State& state, ActorCritic& net, const Matrix& obs) {
  const ActorCriticConfig& cfg = net.config();
  const auto batch = static_cast<int>(obs.cols());
  const Matrix dlogits = RandomMatrix(cfg.n_actions, batch, 4) * (1.0f / batch);
  const Matrix dvalues = RandomMatrix(1, batch, 5) * (1.0f / batch);
  net.Reserve(batch);
  for (auto _ : state) {
    net.Forward(obs);
    net.Backward(dlogits, dvalues);
    benchmark::DoNotOptimize(net.grads().data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * MnkPerSample(cfg) * batch * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
  state.counters["samples/s"] = benchmark::Counter(batch, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ForwardBackward(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0));
  ActorCriticConfig cfg;
  if (!PickPrecision(state, cfg)) return;
  ActorCritic net(cfg, 1);
  TimePasses(state, net, RandomMatrix(cfg.obs_dim, batch, 3));
}
BENCHMARK(BM_ForwardBackward)->ArgsProduct({{64, 512, 2048}, {0, 1}});

// The same float32 pass on obs whose rows are zero where the study's are (the state channel of every cell and the
// colour of the agent's own one: 97 of 147 rows live), with the net skipping them (nn/input_rows.h): the
// compacted packing, the shorter products and the gradient's expansion, against BM_ForwardBackward/B/0 in the same
// run. GFLOP/s counts the full network's work, so it reads as the rate the skipping is worth.
void BM_ForwardBackwardSkippingRows(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0));
  const ActorCriticConfig cfg;
  ActorCritic net(cfg, 1);
  Matrix obs = RandomMatrix(cfg.obs_dim, batch, 3);
  ZeroTheStudysDeadRows(obs);
  InputRows rows;
  rows.Reset(cfg.obs_dim);
  rows.Observe(obs.data(), static_cast<std::size_t>(batch));
  Matrix live(rows.count(), batch);
  for (int c = 0; c < batch; ++c) rows.Select(obs.col(c).data(), live.col(c).data());
  net.SetInputRows(&rows);
  state.SetLabel(std::to_string(rows.count()) + " of " + std::to_string(cfg.obs_dim) + " rows");
  TimePasses(state, net, live);
}
BENCHMARK(BM_ForwardBackwardSkippingRows)->Arg(64)->Arg(512);

// Third argument 1: the obs have the study's rows at zero, which one column's forward skips (dense_forward.cc);
// 0: no zeros, for the same pass over every input in the same run.
void BM_Infer(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0));
  ActorCriticConfig cfg;
  if (!PickPrecision(state, cfg)) return;
  const ActorCritic net(cfg, 1);
  Matrix obs = RandomMatrix(cfg.obs_dim, batch, 6);
  if (state.range(2) != 0) ZeroTheStudysDeadRows(obs);
  Matrix logits(cfg.n_actions, batch), values(1, batch);
  InferenceWorkspace ws;
  PackedPolicy packed;
  const PackedParams policy = packed.Pack(net, net.params().data());
  net.Infer(policy, obs, ws, logits, values);
  for (auto _ : state) {
    net.Infer(policy, obs, ws, logits, values);
    benchmark::DoNotOptimize(logits.data());
    benchmark::ClobberMemory();
  }
  state.counters["samples/s"] = benchmark::Counter(batch, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Infer)->ArgsProduct({{1, 16, 4096}, {0, 1}, {0, 1}});

// One minibatch's optimizer work on the default network (27,528 parameters): clip to global norm, then Adam.
void BM_ClipAndAdamStep(benchmark::State& state) {
  const ActorCriticConfig cfg;
  ActorCritic net(cfg, 1);
  const Matrix g = RandomMatrix(static_cast<Eigen::Index>(net.num_params()), 1, 7) * 0.01f;
  std::copy(g.data(), g.data() + g.size(), net.grads().begin());
  Adam adam(net.num_params());
  for (auto _ : state) {
    benchmark::DoNotOptimize(ClipGradNorm(net.grads(), 1e9f));  // measures the norm; scales by 1
    adam.Step(net.params(), net.grads(), 1e-4);
    benchmark::DoNotOptimize(net.params().data());
    benchmark::ClobberMemory();
  }
  state.counters["params/s"] =
      benchmark::Counter(static_cast<double>(net.num_params()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ClipAndAdamStep);

}  // namespace
}  // namespace gridppo::nn
