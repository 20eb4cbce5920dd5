// Deterministic standard-normal matrices for the nn benchmarks' inputs (fixed seeds: every run times the same data).
#pragma once
#include <random>

#include "nn/types.h"

namespace gridppo::nn::bench {

inline Matrix RandomMatrix(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> d(0.0f, 1.0f);
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = d(gen);
  return m;
}

}  // namespace gridppo::nn::bench
