// Adam and gradient clipping against steps computed by hand (in double, from the formulas in the headers).
#include <gtest/gtest.h>

#include <algorithm>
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

// The step in pieces, as the learner runs it on several threads by parameter range, gives Step's bits for any cut:
// both run the same per-element code, and only the range bounds move (including cuts inside an AVX-512 vector).
TEST(AdamTest, StepRangeOverAnyCutGivesStepsBits) {
  const std::size_t n = 1000 + 7;
  std::vector<float> p0(n), g(n);
  for (std::size_t i = 0; i < n; ++i) {
    p0[i] = std::sin(0.37f * static_cast<float>(i)) * 0.5f;
    g[i] = std::cos(1.3f * static_cast<float>(i)) * 1e-2f;
  }
  for (const std::vector<std::size_t>& cuts : std::vector<std::vector<std::size_t>>{
           {0, n}, {0, 500, n}, {0, 1, 17, 18, 999, n}, {0, 333, 333, 666, n}}) {
    Adam whole(n), pieces(n);
    std::vector<float> a = p0, b = p0;
    for (int step = 0; step < 3; ++step) {
      whole.Step(a, g, 3e-4);
      const AdamStepScalars k = pieces.BeginStep(3e-4);
      for (std::size_t c = cuts.size() - 1; c-- > 0;) pieces.StepRange(k, b, g, cuts[c], cuts[c + 1]);  // any order
    }
    EXPECT_EQ(pieces.step(), whole.step());
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(a[i], b[i]) << "element " << i << ", " << cuts.size() - 1 << " ranges";
      ASSERT_EQ(whole.exp_avg()[i], pieces.exp_avg()[i]);
      ASSERT_EQ(whole.exp_avg_sq()[i], pieces.exp_avg_sq()[i]);
    }
  }
}

// Every element gets the bits of torch's float32 operations in torch's order, the division by sqrt(bc2) included
// (adam.cc multiplies by its reciprocal in double instead): gradients from 1e-30 to 1e3, over a run's worth of steps.
TEST(AdamTest, StepHasTheBitsOfTorchsFloatOperations) {
  const std::size_t n = 4096 + 5;  // a scalar tail after the vectors
  std::vector<float> p(n), g(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = std::sin(0.77f * static_cast<float>(i));
  Adam adam(n);
  std::vector<float> ep = p, em(n, 0.0f), ev(n, 0.0f);
  for (int t = 1; t <= 300; ++t) {
    for (std::size_t i = 0; i < n; ++i) {
      const float scale = std::pow(10.0f, -30.0f + 33.0f * static_cast<float>((i * 37 + t * 11) % n) / n);
      g[i] = std::cos(1.7f * static_cast<float>(i) + 0.3f * static_cast<float>(t)) * scale;
    }
    const double lr = 3e-4 * (1.0 - t / 600.0);
    adam.Step(p, g, lr);
    const float bc2_sqrt = static_cast<float>(std::sqrt(1.0 - std::pow(0.999, t)));
    const float step_size = static_cast<float>(-(lr / (1.0 - std::pow(0.9, t))));
    for (std::size_t i = 0; i < n; ++i) {
      em[i] = std::fma(em[i], 0.9f, 0.1f * g[i]);
      ev[i] = std::fma(ev[i], 0.999f, 0.001f * g[i] * g[i]);
      const float denom = std::sqrt(ev[i]) / bc2_sqrt + 1e-5f;
      ep[i] = std::fma(step_size, em[i] / denom, ep[i]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(p[i], ep[i]) << "step " << t << " element " << i;
      ASSERT_EQ(adam.exp_avg_sq()[i], ev[i]) << "step " << t << " element " << i;
    }
  }
}

// grad_scale in StepRange is the same as scaling the gradient first (ScaleGrads) and stepping on it.
TEST(AdamTest, StepRangesGradScaleIsScalingTheGradientFirst) {
  const std::size_t n = 100 + 3;
  std::vector<float> p0(n), g(n);
  for (std::size_t i = 0; i < n; ++i) {
    p0[i] = std::cos(0.21f * static_cast<float>(i));
    g[i] = std::sin(2.1f * static_cast<float>(i)) * 0.3f;
  }
  Adam scaled_first(n), scaled_inline(n);
  std::vector<float> a = p0, b = p0, clipped = g;
  const float coef = ClipCoef(GradNorm(g), 0.05f);
  ASSERT_LT(coef, 1.0f);
  ScaleGrads(clipped, coef);
  scaled_first.Step(a, clipped, 1e-3);
  scaled_inline.StepRange(scaled_inline.BeginStep(1e-3), b, g, 0, n, coef);
  EXPECT_EQ(a, b);
  EXPECT_TRUE(std::equal(scaled_first.exp_avg_sq().begin(), scaled_first.exp_avg_sq().end(),
                         scaled_inline.exp_avg_sq().begin()));
}

// ClipGradNorm is its three parts in order, and the norm is the sum of squares' root.
TEST(ClipGradNormTest, IsGradNormClipCoefAndScaleGrads) {
  std::vector<float> g(203);
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = std::sin(0.9f * static_cast<float>(i)) * 3.0f;
  std::vector<float> parts = g;
  const float norm = GradNorm(parts);
  EXPECT_EQ(norm, static_cast<float>(std::sqrt(SumSquares(parts))));
  ScaleGrads({parts.data(), 100}, ClipCoef(norm, 0.5f));
  ScaleGrads({parts.data() + 100, parts.size() - 100}, ClipCoef(norm, 0.5f));
  EXPECT_EQ(ClipGradNorm(g, 0.5f), norm);
  EXPECT_EQ(g, parts);
  EXPECT_EQ(ClipCoef(0.25f, 0.5f), 1.0f);
}

}  // namespace
}  // namespace gridppo::nn
