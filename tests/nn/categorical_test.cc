// Categorical head against direct formulas (in double), extreme logits, inverse-CDF sampling and argmax.
#include "nn/categorical.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "test_util.h"

namespace gridppo::nn {
namespace {

TEST(CategoricalTest, LogProbAndEntropyMatchDirectFormulas) {
  const Matrix z = testing::RandomMatrix(7, 16, 5, 3.0f);
  Matrix logp(7, 16);
  LogSoftmax(z, logp);
  std::vector<std::int32_t> actions(16);
  for (int i = 0; i < 16; ++i) actions[static_cast<std::size_t>(i)] = i % 7;
  std::vector<float> lp(16), h(16);
  LogProb(logp, actions, lp);
  Entropy(logp, h);
  for (int c = 0; c < 16; ++c) {
    double sum = 0;
    for (int j = 0; j < 7; ++j) sum += std::exp(static_cast<double>(z(j, c)));
    double ent = 0;
    for (int j = 0; j < 7; ++j) {
      const double p = std::exp(static_cast<double>(z(j, c))) / sum;
      ent -= p * std::log(p);
    }
    const double expect_lp = z(actions[static_cast<std::size_t>(c)], c) - std::log(sum);
    EXPECT_NEAR(lp[static_cast<std::size_t>(c)], expect_lp, 1e-6 * (1 + std::fabs(expect_lp)));
    EXPECT_NEAR(h[static_cast<std::size_t>(c)], ent, 1e-6);
    EXPECT_NEAR(logp.col(c).array().exp().sum(), 1.0f, 1e-6f);
  }
}

TEST(CategoricalTest, ExtremeLogitsStayFinite) {
  const float inf = std::numeric_limits<float>::infinity();
  Matrix z(4, 4);
  z.col(0) << 1e30f, 0.0f, -1e30f, 5.0f;      // one dominant entry
  z.col(1) << -inf, 0.0f, 0.0f, -inf;         // masked entries: two equal survivors
  z.col(2) << -1e30f, 3.0f, 3.0f, -1e30f;     // huge negatives next to ordinary values
  z.col(3) << -1e30f, -1e30f, -1e30f, -1e30f;  // all huge: float32 absorbs log(4) into -1e30
  Matrix logp(4, 4);
  LogSoftmax(z, logp);
  std::vector<float> h(4), lp(4);
  Entropy(logp, h);
  const std::vector<std::int32_t> actions{0, 1, 2, 3};
  LogProb(logp, actions, lp);
  EXPECT_EQ(lp[0], 0.0f);
  EXPECT_EQ(h[0], 0.0f);
  EXPECT_NEAR(lp[1], -std::log(2.0f), 1e-7f);
  EXPECT_NEAR(h[1], std::log(2.0f), 1e-7f);
  EXPECT_EQ(logp(0, 1), -inf);  // torch keeps -inf in the normalized logits; the entropy clamp hides it
  EXPECT_NEAR(lp[2], -std::log(2.0f), 1e-7f);
  EXPECT_NEAR(h[2], std::log(2.0f), 1e-7f);
  EXPECT_FLOAT_EQ(logp(0, 2), -1e30f);
  // torch float32 gives exactly this too: logsumexp = -1e30, so logp = 0 and entropy = -sum(0 * 1/4) = 0.
  EXPECT_EQ(lp[3], 0.0f);
  EXPECT_EQ(h[3], 0.0f);
  // The backward must not produce nan from 0 * -inf, and a masked entry gets no gradient.
  Matrix dz(4, 4);
  const std::vector<float> c_lp(4, 1.0f), c_ent(4, 0.5f);
  CategoricalBackward(logp, actions, c_lp, c_ent, dz);
  EXPECT_TRUE(dz.allFinite()) << dz;
  EXPECT_EQ(dz(0, 1), 0.0f);
  EXPECT_EQ(dz(3, 1), 0.0f);
  // Column 1: d logp_1 / dz = onehot - p = (0, 0.5, -0.5, 0); entropy at its maximum over the support: dH = 0.
  EXPECT_NEAR(dz(1, 1), 0.5f, 1e-7f);
  EXPECT_NEAR(dz(2, 1), -0.5f, 1e-7f);
}

TEST(CategoricalTest, FusedEntropyAndBackwardGiveTheSameBits) {
  Matrix z = testing::RandomMatrix(7, 12, 9, 4.0f);
  z(2, 3) = -1e30f;  // a zero-probability entry
  z(0, 5) = -std::numeric_limits<float>::infinity();
  Matrix logp(7, 12), probs(7, 12), d_plain(7, 12), d_fused(7, 12);
  LogSoftmax(z, logp);
  std::vector<std::int32_t> actions(12);
  std::vector<float> c_lp(12), c_ent(12), h_plain(12), h_fused(12);
  for (int i = 0; i < 12; ++i) {
    actions[static_cast<std::size_t>(i)] = (i * 3) % 7;
    c_lp[static_cast<std::size_t>(i)] = 0.1f * static_cast<float>(i - 5);
    c_ent[static_cast<std::size_t>(i)] = -0.01f;
  }
  Entropy(logp, h_plain);
  CategoricalBackward(logp, actions, c_lp, c_ent, d_plain);
  EntropyAndProbs(logp, h_fused, probs);
  CategoricalBackward(logp, probs, h_fused, actions, c_lp, c_ent, d_fused);
  EXPECT_TRUE(h_plain == h_fused);
  EXPECT_TRUE(d_plain == d_fused);
  EXPECT_TRUE(probs.colwise().sum().isApproxToConstant(1.0f, 1e-6f));
}

// The training path's functions give every column the numbers it gets alone (one column runs the scalar loop; 16
// or more run in lanes where the build has AVX-512), bit for bit: 1027 columns, so 64 blocks of 16 and a tail, with
// extreme but finite logits in two blocks and an infinite one in another (which falls back to the scalar loop); for
// 7 actions (Minigrid's), for 8, 16 and 32 (the widest head in lanes) and for 33 (the scalar loop), with the logits
// as a block of a taller matrix (an outer stride past the rows), and LogSoftmax in place.
TEST(CategoricalTest, EveryColumnGetsTheNumbersItGetsAlone) {
  const int cols = 1027;
  for (const int actions : {7, 8, 16, 32, 33}) {
    const std::string shape = std::to_string(actions) + " actions";
    Matrix tall = testing::RandomMatrix(actions + 3, cols, static_cast<std::uint32_t>(21 + actions), 6.0f);
    auto z = tall.topRows(actions);
    z(2, 3) = -1e30f;
    z(5, 9) = 1e30f;
    z(0, 40) = -std::numeric_limits<float>::infinity();
    z.col(50).setConstant(-3e38f);
    const Vector old = testing::RandomMatrix(cols, 1, 22, 2.0f);
    Matrix logp(actions, cols), probs(actions, cols);
    std::vector<float> h(cols), ratio(cols), lp(cols);
    LogSoftmax(z, logp);
    EntropyAndProbs(logp, h, probs);
    for (int c = 0; c < cols; ++c) lp[static_cast<std::size_t>(c)] = logp(c % actions, c);
    ProbabilityRatio(lp, {old.data(), static_cast<std::size_t>(cols)}, ratio);
    for (int c = 0; c < cols; ++c) {
      Matrix logp1(actions, 1), probs1(actions, 1);
      float h1 = 0, r1 = 0;
      LogSoftmax(z.col(c), logp1);
      EntropyAndProbs(logp1, {&h1, 1}, probs1);
      const float lp1 = logp1(c % actions, 0);
      ProbabilityRatio({&lp1, 1}, {old.data() + c, 1}, {&r1, 1});
      for (int j = 0; j < actions; ++j) {
        ASSERT_TRUE(testing::SameBits(logp(j, c), logp1(j, 0))) << shape << ", logp column " << c << " row " << j;
        ASSERT_TRUE(testing::SameBits(probs(j, c), probs1(j, 0))) << shape << ", probs column " << c << " row " << j;
      }
      ASSERT_TRUE(testing::SameBits(h[static_cast<std::size_t>(c)], h1)) << shape << ", entropy column " << c;
      ASSERT_TRUE(testing::SameBits(ratio[static_cast<std::size_t>(c)], r1)) << shape << ", ratio column " << c;
    }
    std::vector<float> h_plain(cols);
    Entropy(logp, h_plain);  // always the scalar loop
    EXPECT_TRUE(h_plain == h) << shape;
    Matrix in_place = z;
    LogSoftmax(in_place, in_place);
    EXPECT_TRUE(in_place == logp) << shape << ": in place";
  }
}

TEST(CategoricalTest, SampleInvertsTheCdf) {
  // p = softmax(log(1,2,3,4)) = (0.1, 0.2, 0.3, 0.4): CDF 0.1, 0.3, 0.6, 1.0.
  const float z[4] = {std::log(1.0f), std::log(2.0f), std::log(3.0f), std::log(4.0f)};
  EXPECT_EQ(Sample(z, 4, 0.0), 0);
  EXPECT_EQ(Sample(z, 4, 0.0999), 0);
  EXPECT_EQ(Sample(z, 4, 0.1001), 1);
  EXPECT_EQ(Sample(z, 4, 0.2999), 1);
  EXPECT_EQ(Sample(z, 4, 0.3001), 2);
  EXPECT_EQ(Sample(z, 4, 0.5999), 2);
  EXPECT_EQ(Sample(z, 4, 0.6001), 3);
  EXPECT_EQ(Sample(z, 4, std::nextafter(1.0, 0.0)), 3);
}

TEST(CategoricalTest, SampleNeverPicksZeroProbabilityEntries) {
  const float inf = std::numeric_limits<float>::infinity();
  const float z[5] = {-inf, 0.0f, -inf, 0.0f, -inf};
  for (double u : {0.0, 0.25, 0.4999, 0.5, 0.75, std::nextafter(1.0, 0.0)}) {
    const int a = Sample(z, 5, u);
    EXPECT_TRUE(a == 1 || a == 3) << u;
  }
  EXPECT_EQ(Sample(z, 5, std::nextafter(1.0, 0.0)), 3);
}

TEST(CategoricalTest, SampleFrequenciesFollowTheProbabilities) {
  const float z[3] = {0.0f, 1.0f, 2.0f};
  const double e = std::exp(1.0), e2 = std::exp(2.0), tot = 1 + e + e2;
  int counts[3] = {0, 0, 0};
  const int n = 30000;
  for (int i = 0; i < n; ++i) ++counts[Sample(z, 3, (i + 0.5) / n)];  // stratified u: counts are near-exact
  EXPECT_NEAR(counts[0], n / tot, 2);
  EXPECT_NEAR(counts[1], n * e / tot, 2);
  EXPECT_NEAR(counts[2], n * e2 / tot, 2);
}

TEST(CategoricalTest, ArgmaxTakesTheFirstMaximum) {
  const float z[5] = {0.5f, 2.0f, -1.0f, 2.0f, 1.0f};
  EXPECT_EQ(Argmax(z, 5), 1);
  const float w[3] = {-3.0f, -2.0f, -2.5f};
  EXPECT_EQ(Argmax(w, 3), 1);
}

}  // namespace
}  // namespace gridppo::nn
