// Orthogonal and PyTorch-default initialization: shapes, gains, bounds, determinism, and init.json's properties.
#include "nn/init.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "nn/actor_critic.h"

namespace gridppo::nn {
namespace {

Eigen::MatrixXd TorchWeight(const float* flat, const TensorSlot& t) {
  // Row-major [out, in] bytes == column-major [in, out]: transpose to get W.
  return ConstMatrixMap(flat + t.offset, t.shape[1], t.shape[0]).cast<double>().transpose();
}

void ExpectOrthogonal(const Eigen::MatrixXd& w, double gain, double tol) {
  const Eigen::MatrixXd gram = w.rows() <= w.cols() ? Eigen::MatrixXd(w * w.transpose())
                                                    : Eigen::MatrixXd(w.transpose() * w);
  const Eigen::MatrixXd target = gain * gain * Eigen::MatrixXd::Identity(gram.rows(), gram.cols());
  EXPECT_LT((gram - target).cwiseAbs().maxCoeff(), tol * gain * gain);
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(w).singularValues();
  EXPECT_NEAR(sv.minCoeff(), gain, tol * gain);
  EXPECT_NEAR(sv.maxCoeff(), gain, tol * gain);
}

TEST(InitTest, OrthogonalMatchesSb3GainsFromInitJson) {
  std::ifstream in(std::string(GRIDPPO_SHARED_DIR) + "/reference/init.json");
  ASSERT_TRUE(in) << "reference/init.json not found";
  const nlohmann::json ref = nlohmann::json::parse(in);
  const ActorCritic net(ActorCriticConfig{}, 7);
  ASSERT_EQ(ref["ortho_init"]["modules"].size(), 6u);
  for (const auto& m : ref["ortho_init"]["modules"]) {
    const std::string name = m["module"].get<std::string>();
    const TensorSlot& w = net.tensor(name + ".weight");
    EXPECT_EQ(w.shape, m["weight_shape"].get<std::vector<std::int64_t>>()) << name;
    const double gain = m["ortho_gain"].get<double>();
    // float32 rounding of gain * Q: SB3's own deviation is ~1.3e-6 absolute on gain^2 = 2.
    ExpectOrthogonal(TorchWeight(net.params().data(), w), gain, 2e-6);
    const TensorSlot& b = net.tensor(name + ".bias");
    for (std::size_t i = 0; i < b.size; ++i) EXPECT_EQ(net.params()[b.offset + i], 0.0f) << name;
  }
}

TEST(InitTest, OrthogonalHandlesTallWideAndSquare) {
  for (auto [out, in] : {std::pair{3, 10}, std::pair{10, 3}, std::pair{8, 8}, std::pair{1, 64}}) {
    std::vector<float> w(static_cast<std::size_t>(out * in)), b(static_cast<std::size_t>(out), 1.0f);
    InitStream stream(99, 0);
    InitLinearOrthogonal(MatrixMap(w.data(), in, out), VectorMap(b.data(), out), 0.5, stream);
    ExpectOrthogonal(ConstMatrixMap(w.data(), in, out).cast<double>().transpose(), 0.5, 1e-6);
    for (float v : b) EXPECT_EQ(v, 0.0f);
  }
}

TEST(InitTest, DefaultInitHasPyTorchBounds) {
  std::ifstream in(std::string(GRIDPPO_SHARED_DIR) + "/reference/init.json");
  ASSERT_TRUE(in);
  const nlohmann::json ref = nlohmann::json::parse(in);
  ActorCriticConfig cfg;
  cfg.init = Init::kDefault;
  const ActorCritic net(cfg, 3);
  for (const auto& m : ref["ortho_init"]["modules"]) {
    const std::string name = m["module"].get<std::string>();
    const double bound = m["default_linear_init_bound_1_over_sqrt_fan_in"].get<double>();
    for (const char* part : {".weight", ".bias"}) {
      const TensorSlot& t = net.tensor(name + part);
      double lo = 1, hi = -1, sum = 0;
      for (std::size_t i = 0; i < t.size; ++i) {
        const double v = net.params()[t.offset + i];
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        sum += v;
      }
      EXPECT_GE(lo, -bound) << name << part;
      EXPECT_LE(hi, bound) << name << part;
      if (t.size >= 64) {  // uniform over the whole range: extremes near the bounds, mean near 0
        EXPECT_GT(hi, 0.8 * bound) << name << part;
        EXPECT_LT(lo, -0.8 * bound) << name << part;
        EXPECT_LT(std::fabs(sum / static_cast<double>(t.size)), 0.25 * bound) << name << part;
      }
    }
  }
  EXPECT_NEAR(ref["default_linear_init"]["check_bound_fan_in_147"]["kaiming_formula"].get<double>(),
              1.0 / std::sqrt(147.0), 1e-15);
}

TEST(InitTest, SameSeedSameParametersOtherSeedOtherParameters) {
  const ActorCritic a(ActorCriticConfig{}, 42), b(ActorCriticConfig{}, 42), c(ActorCriticConfig{}, 43);
  ASSERT_EQ(a.num_params(), b.num_params());
  EXPECT_TRUE(std::equal(a.params().begin(), a.params().end(), b.params().begin()));
  EXPECT_FALSE(std::equal(a.params().begin(), a.params().end(), c.params().begin()));
}

TEST(InitTest, UniformStreamIsInUnitInterval) {
  InitStream s(1, 2);
  double lo = 1, hi = 0;
  for (int i = 0; i < 10000; ++i) {
    const double u = s.Uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  EXPECT_LT(lo, 0.001);
  EXPECT_GT(hi, 0.999);
}

TEST(InitTest, NamesRoundTripAndBadNameIsRejected) {
  EXPECT_EQ(ParseInit("default"), Init::kDefault);
  EXPECT_EQ(ParseInit("orthogonal"), Init::kOrthogonal);
  try {
    ParseInit("xavier");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "init must be one of default, orthogonal (got 'xavier')");
  }
}

}  // namespace
}  // namespace gridppo::nn
