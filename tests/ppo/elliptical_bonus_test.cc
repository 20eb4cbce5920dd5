// EllipticalBonus: Sherman-Morrison keeps Lambda^{-1} accurate, the bonus shrinks for states seen again, resets work.
#include "ppo/elliptical_bonus.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

namespace gridppo::ppo {
namespace {

TEST(EllipticalBonusTest, ShermanMorrisonStaysWithin1e4OfTheDirectInverseAfter10000Updates) {
  constexpr int kDim = 64;
  EllipticalBonus bonus(kDim, 1.0, 1);
  std::mt19937 rng(123);  // fixed seed: the features are arbitrary test data
  std::normal_distribution<float> normal(0.0f, 1.0f);
  Eigen::MatrixXd lambda = Eigen::MatrixXd::Identity(kDim, kDim);
  std::vector<float> phi(kDim);
  for (int n = 0; n < 10000; ++n) {
    for (float& x : phi) x = std::tanh(normal(rng));  // tanh features, like the value trunk's last layer
    Eigen::VectorXd p(kDim);
    for (int i = 0; i < kDim; ++i) p[i] = phi[i];
    const double expected = std::sqrt(p.dot(lambda.ldlt().solve(p)));
    if (n % 1000 == 0) {
      EXPECT_NEAR(bonus.Observe(0, phi.data()), expected, 1e-4 * expected) << "update " << n;
    } else {
      bonus.Observe(0, phi.data());
    }
    lambda += p * p.transpose();
  }
  const Eigen::MatrixXd direct = lambda.inverse();
  const double rel = (bonus.inverse(0) - direct).norm() / direct.norm();
  EXPECT_LT(rel, 1e-4);
}

TEST(EllipticalBonusTest, BonusShrinksForAStateSeenRepeatedly) {
  EllipticalBonus bonus(8, 1.0, 1);
  const std::vector<float> phi = {0.5f, -0.25f, 0.1f, 0.9f, 0.0f, -0.7f, 0.3f, 0.2f};
  double previous = bonus.Observe(0, phi.data());
  EXPECT_NEAR(previous, std::sqrt(0.25 + 0.0625 + 0.01 + 0.81 + 0.49 + 0.09 + 0.04), 1e-6);  // |phi| / sqrt(lambda)
  for (int n = 0; n < 20; ++n) {
    const double b = bonus.Observe(0, phi.data());
    EXPECT_LT(b, previous);
    previous = b;
  }
  // A direction never seen keeps its full bonus; reset restores the prior.
  std::vector<float> other(8, 0.0f);
  other[4] = 1.0f;
  EXPECT_NEAR(bonus.Observe(0, other.data()), 1.0, 1e-6);
  bonus.Reset(0);
  EXPECT_NEAR(bonus.Observe(0, phi.data()), std::sqrt(1.7525), 1e-6);
}

TEST(EllipticalBonusTest, SlotsAreIndependentAndLambdaMustBePositive) {
  EllipticalBonus bonus(2, 4.0, 2);
  const float phi[2] = {1.0f, 0.0f};
  EXPECT_NEAR(bonus.Observe(0, phi), 0.5, 1e-12);  // 1 / sqrt(lambda = 4)
  EXPECT_NEAR(bonus.Observe(1, phi), 0.5, 1e-12);
  EXPECT_LT(bonus.Observe(0, phi), 0.5);
  try {
    EllipticalBonus bad(2, 0.0, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "oppo.bonus_lambda must be > 0 (got 0)");
  }
}

TEST(EllipticalBonusTest, StateActionBlocksKeepASeldomTakenActionOptimistic) {
  // phi = (1, 0), lambda = 1: the n-th visit of a block scores 1 / sqrt(1 + n) (phi^T (I + n phi phi^T)^-1 phi).
  Config cfg;
  cfg.oppo.bonus_features = BonusFeatures::kStateAction;
  const BonusSlots layout = BonusLayout(cfg.oppo, 4, 3);
  ASSERT_EQ(layout.count(), 3);  // multi-batch scope: one block per action, shared by every env
  EllipticalBonus bonus(2, 1.0, layout.count());
  const float phi[2] = {1.0f, 0.0f};
  EXPECT_NEAR(bonus.Observe(layout, 0, 0, true, phi), 1.0, 1e-12);
  EXPECT_NEAR(bonus.Observe(layout, 1, 0, false, phi), 1.0 / std::sqrt(2.0), 1e-12);  // env 1 shares the block
  EXPECT_NEAR(bonus.Observe(layout, 2, 0, true, phi), 1.0 / std::sqrt(3.0), 1e-12);   // no reset in this scope
  EXPECT_NEAR(bonus.Observe(layout, 0, 2, false, phi), 1.0, 1e-12);  // action 2 in the same state: still new
  // Episode scope: each env owns its blocks and drops them at its episode start.
  cfg.oppo.bonus_scope = BonusScope::kEpisode;
  const BonusSlots per_env = BonusLayout(cfg.oppo, 2, 3);
  ASSERT_EQ(per_env.count(), 6);
  EXPECT_EQ(per_env.Slot(1, 2), 5);
  EllipticalBonus episodic(2, 1.0, per_env.count());
  EXPECT_NEAR(episodic.Observe(per_env, 1, 1, false, phi), 1.0, 1e-12);
  EXPECT_NEAR(episodic.Observe(per_env, 1, 1, false, phi), 1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(episodic.Observe(per_env, 0, 1, false, phi), 1.0, 1e-12);
  EXPECT_NEAR(episodic.Observe(per_env, 1, 1, true, phi), 1.0, 1e-12);  // env 1's new episode
}

}  // namespace
}  // namespace gridppo::ppo
