// Helpers shared by the nn tests: deterministic random matrices and a central finite-difference checker.
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <unistd.h>

#include "nn/types.h"

namespace gridppo::nn::testing {

inline Matrix RandomMatrix(Eigen::Index rows, Eigen::Index cols, std::uint32_t seed, float scale = 1.0f) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> dist(0.0f, scale);
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = dist(gen);
  return m;
}

// Compares analytic dL/dx_i against (L(x + h e_i) - L(x - h e_i)) / 2h for every entry of x (float32 loss
// evaluated with double accumulation by the caller). Tolerance: |fd - an| <= atol + rtol * |an|.
inline void ExpectGradientMatches(float* x, std::size_t n, const std::function<double()>& loss, const float* analytic,
                                  float h, double atol, double rtol, const std::string& what) {
  int failures = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float saved = x[i];
    x[i] = saved + h;
    const double lp = loss();
    x[i] = saved - h;
    const double lm = loss();
    x[i] = saved;
    const double fd = (lp - lm) / (2.0 * static_cast<double>(h));
    const double an = analytic[i];
    if (std::fabs(fd - an) > atol + rtol * std::fabs(an) && failures++ < 5) {
      ADD_FAILURE() << what << "[" << i << "]: finite difference " << fd << " vs analytic " << an;
    }
  }
  EXPECT_EQ(failures, 0) << what;
}

// Bitwise equality (distinguishes -0 from +0 and compares NaN payloads), for results that must be bit-identical.
inline bool SameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

inline std::filesystem::path TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             ("gridppo_nn_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
              std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace gridppo::nn::testing
