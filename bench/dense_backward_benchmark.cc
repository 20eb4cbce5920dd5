// Measures nn/dense_backward.h: dL/dW^T = x dz^T and dL/dx = W^T dz at the actor-critic's shapes (147 -> 64 and
// 64 -> 64 per shard of 32 or a minibatch of 64, and the 7-action head), against the Eigen products the same
// functions ran before (and still run without AVX2), in the same run and under the same load. GFLOP/s
// counts 2 * in * out * batch per product.
#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include "nn/dense_backward.h"
#include "nn/types.h"
#include "random_matrix.h"

namespace gridppo::nn {
namespace {

using bench::RandomMatrix;

// Args {in, out, batch}. dW's operands are x [in x batch] and dz [out x batch] into [in x out]; dx's are W^T
// [in x out] (W's row-major bytes) and dz into [in x batch]. `product(x_or_w, dz, result)` is timed.
enum class Which { kGradWeight, kGradInput };

template <typename Product>
void TimeProduct(benchmark::State& state, Which which, Product&& product) {
  const int in = static_cast<int>(state.range(0)), out = static_cast<int>(state.range(1)),
            batch = static_cast<int>(state.range(2));
  const Matrix a = which == Which::kGradWeight ? RandomMatrix(in, batch, 1) : RandomMatrix(in, out, 3);
  const Matrix dz = RandomMatrix(out, batch, 2);
  Matrix result = which == Which::kGradWeight ? Matrix(in, out) : Matrix(in, batch);
  for (auto _ : state) {
    product(a, dz, result);
    benchmark::DoNotOptimize(result.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * in * out * batch * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_GradWeight(benchmark::State& state) {
  TimeProduct(state, Which::kGradWeight, [](const Matrix& x, const Matrix& dz, Matrix& gwt) {
    DenseGradWeight(x.data(), x.rows(), static_cast<int>(x.rows()), dz.data(), dz.rows(), static_cast<int>(dz.rows()),
                    static_cast<int>(x.cols()), gwt.data());
  });
}
void BM_EigenGradWeight(benchmark::State& state) {
  TimeProduct(state, Which::kGradWeight,
              [](const Matrix& x, const Matrix& dz, Matrix& gwt) { gwt.noalias() = x * dz.transpose(); });
}
void BM_GradInput(benchmark::State& state) {
  TimeProduct(state, Which::kGradInput, [](const Matrix& wt, const Matrix& dz, Matrix& dx) {
    DenseGradInput(wt.data(), static_cast<int>(wt.rows()), static_cast<int>(wt.cols()), dz.data(), dz.rows(),
                   static_cast<int>(dz.cols()), dx.data(), dx.rows());
  });
}
void BM_EigenGradInput(benchmark::State& state) {
  TimeProduct(state, Which::kGradInput, [](const Matrix& wt, const Matrix& dz, Matrix& dx) { dx.noalias() = wt * dz; });
}

// {in, out, batch}: the first layer's dW (its dx is never needed), the second layer's and the head's dW and dx.
#define GRIDPPO_GRAD_WEIGHT_SHAPES \
  ->Args({147, 64, 32})->Args({147, 64, 64})->Args({64, 64, 32})->Args({64, 64, 64})->Args({64, 7, 64})
#define GRIDPPO_GRAD_INPUT_SHAPES ->Args({64, 64, 32})->Args({64, 64, 64})->Args({64, 7, 64})
BENCHMARK(BM_GradWeight) GRIDPPO_GRAD_WEIGHT_SHAPES;
BENCHMARK(BM_EigenGradWeight) GRIDPPO_GRAD_WEIGHT_SHAPES;
BENCHMARK(BM_GradInput) GRIDPPO_GRAD_INPUT_SHAPES;
BENCHMARK(BM_EigenGradInput) GRIDPPO_GRAD_INPUT_SHAPES;

}  // namespace
}  // namespace gridppo::nn
