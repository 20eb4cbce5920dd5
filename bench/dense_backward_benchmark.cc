// Measures nn/dense_backward.h: dL/dW^T = x dz^T and dL/dx = W^T dz at the actor-critic's shapes (147 -> 64 and
// 64 -> 64 per shard of 32 or a minibatch of 64, and the 7-action head), against the Eigen products the same
// functions ran before (and still run where the CPU has AVX-512), in the same run and under the same load. GFLOP/s
// counts 2 * in * out * batch per product.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <random>

#include "nn/dense_backward.h"
#include "nn/types.h"

namespace gridppo::nn {
namespace {

Matrix Random(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> d(0.0f, 1.0f);
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = d(gen);
  return m;
}

struct Shape {
  int in, out, batch;
  explicit Shape(const benchmark::State& s)
      : in(static_cast<int>(s.range(0))), out(static_cast<int>(s.range(1))), batch(static_cast<int>(s.range(2))) {}
  void Count(benchmark::State& s) const {
    s.counters["GFLOP/s"] = benchmark::Counter(2.0 * in * out * batch * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  }
};

void BM_GradWeight(benchmark::State& state) {
  const Shape sh(state);
  const Matrix x = Random(sh.in, sh.batch, 1), dz = Random(sh.out, sh.batch, 2);
  Matrix gwt(sh.in, sh.out);
  for (auto _ : state) {
    DenseGradWeight(x.data(), sh.in, sh.in, dz.data(), sh.out, sh.out, sh.batch, gwt.data());
    benchmark::DoNotOptimize(gwt.data());
    benchmark::ClobberMemory();
  }
  sh.Count(state);
}

void BM_EigenGradWeight(benchmark::State& state) {
  const Shape sh(state);
  const Matrix x = Random(sh.in, sh.batch, 1), dz = Random(sh.out, sh.batch, 2);
  Matrix gwt(sh.in, sh.out);
  for (auto _ : state) {
    gwt.noalias() = x * dz.transpose();
    benchmark::DoNotOptimize(gwt.data());
    benchmark::ClobberMemory();
  }
  sh.Count(state);
}

void BM_GradInput(benchmark::State& state) {
  const Shape sh(state);
  const Matrix w = Random(sh.in, sh.out, 3), dz = Random(sh.out, sh.batch, 2);  // W^T [in x out] == W row-major
  Matrix dx(sh.in, sh.batch);
  for (auto _ : state) {
    DenseGradInput(w.data(), sh.in, sh.out, dz.data(), sh.out, sh.batch, dx.data(), sh.in);
    benchmark::DoNotOptimize(dx.data());
    benchmark::ClobberMemory();
  }
  sh.Count(state);
}

void BM_EigenGradInput(benchmark::State& state) {
  const Shape sh(state);
  const Matrix w = Random(sh.in, sh.out, 3), dz = Random(sh.out, sh.batch, 2);
  Matrix dx(sh.in, sh.batch);
  for (auto _ : state) {
    dx.noalias() = w * dz;
    benchmark::DoNotOptimize(dx.data());
    benchmark::ClobberMemory();
  }
  sh.Count(state);
}

// {in, out, batch}: the first layer's dW (its dx is never needed), the second layer's and the head's dW and dx.
#define GRIDPPO_BACKWARD_SHAPES \
  ->Args({147, 64, 32})->Args({147, 64, 64})->Args({64, 64, 32})->Args({64, 64, 64})->Args({64, 7, 64})
BENCHMARK(BM_GradWeight) GRIDPPO_BACKWARD_SHAPES;
BENCHMARK(BM_EigenGradWeight) GRIDPPO_BACKWARD_SHAPES;
BENCHMARK(BM_GradInput)->Args({64, 64, 32})->Args({64, 64, 64})->Args({64, 7, 64});
BENCHMARK(BM_EigenGradInput)->Args({64, 64, 32})->Args({64, 64, 64})->Args({64, 7, 64});

}  // namespace
}  // namespace gridppo::nn
