// Adam and gradient clipping against steps computed by hand (in double, from the formulas in the headers).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "nn/adam.h"
#include "nn/clip_grad_norm.h"

namespace gridppo::nn {
namespace {

TEST(AdamTest, ThreeStepsMatchHandComputation) {
  const AdamOptions opt{0.9, 0.999, 1e-5};
  Adam adam(3, opt);
  std::vector<float> p{0.5f, -1.0f, 2.0f};
  const std::vector<std::vector<float>> g{{0.1f, -2.0f, 3e-6f}, {-0.3f, 1.0f, 0.0f}, {0.2f, 0.5f, -1e-4f}};
  const std::vector<double> lrs{1e-3, 5e-4, 2e-3};  // a schedule: lr changes per step
  std::vector<double> ep{0.5, -1.0, 2.0}, em(3, 0.0), ev(3, 0.0);
  for (int t = 1; t <= 3; ++t) {
    adam.Step(p, g[static_cast<std::size_t>(t - 1)], lrs[static_cast<std::size_t>(t - 1)]);
    for (std::size_t i = 0; i < 3; ++i) {
      const double gi = g[static_cast<std::size_t>(t - 1)][i];
      em[i] = 0.9 * em[i] + 0.1 * gi;
      ev[i] = 0.999 * ev[i] + 0.001 * gi * gi;
      const double bc1 = 1 - std::pow(0.9, t), bc2 = 1 - std::pow(0.999, t);
      ep[i] -= lrs[static_cast<std::size_t>(t - 1)] / bc1 * em[i] / (std::sqrt(ev[i]) / std::sqrt(bc2) + 1e-5);
      EXPECT_NEAR(p[i], ep[i], 1e-7 * (1 + std::fabs(ep[i]))) << "step " << t << " entry " << i;
      EXPECT_NEAR(adam.exp_avg()[i], em[i], 1e-7);
      EXPECT_NEAR(adam.exp_avg_sq()[i], ev[i], 1e-9);
    }
  }
  EXPECT_EQ(adam.step(), 3);
}

TEST(AdamTest, FirstStepIsLrTimesSignWhereEpsIsNegligible) {
  // Step 1: p -= lr * g / (|g| + eps): eps matters for |g| ~ 1e-5 (SB3's eps), not for |g| >> eps.
  Adam adam(2, {0.9, 0.999, 1e-5});
  std::vector<float> p{0.0f, 0.0f};
  const std::vector<float> g{4.0f, 1e-5f};
  adam.Step(p, g, 1e-4);
  EXPECT_NEAR(p[0], -1e-4 * 4.0 / (4.0 + 1e-5), 1e-11);
  EXPECT_NEAR(p[1], -1e-4 * 0.5, 1e-11);  // g / (|g| + eps) = 1/2
}

TEST(AdamTest, StateRoundTripsAndResumesIdentically) {
  Adam a(2), b(2);
  std::vector<float> pa{1.0f, 2.0f}, pb;
  const std::vector<float> g{0.3f, -0.7f};
  a.Step(pa, g, 1e-3);
  b.SetState(a.step(), a.exp_avg(), a.exp_avg_sq());
  pb = pa;
  a.Step(pa, g, 1e-3);
  b.Step(pb, g, 1e-3);
  EXPECT_EQ(pa, pb);
  try {
    b.SetState(1, std::vector<float>(3), std::vector<float>(2));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "adam state must have 2 entries (got 3 and 2)");
  }
}

TEST(ClipGradNormTest, ScalesByMaxNormOverNormPlusEpsilon) {
  std::vector<float> g{3.0f, 4.0f, 0.0f, -12.0f};  // norm 13
  const float norm = ClipGradNorm(g, 0.5f);
  EXPECT_FLOAT_EQ(norm, 13.0f);
  const double coef = 0.5 / (13.0 + 1e-6);
  EXPECT_NEAR(g[0], 3.0 * coef, 1e-8);
  EXPECT_NEAR(g[3], -12.0 * coef, 1e-8);
  double n2 = 0;
  for (float v : g) n2 += static_cast<double>(v) * v;
  EXPECT_NEAR(std::sqrt(n2), 0.5, 1e-7);
}

TEST(ClipGradNormTest, LeavesSmallGradientsAlone) {
  std::vector<float> g{0.1f, -0.2f};
  const std::vector<float> before = g;
  const float norm = ClipGradNorm(g, 0.5f);
  EXPECT_NEAR(norm, std::sqrt(0.05), 1e-7);
  EXPECT_EQ(g, before);  // coefficient min(., 1) = 1 exactly
}

}  // namespace
}  // namespace gridppo::nn
