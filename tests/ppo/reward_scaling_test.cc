// OPPO+ reward scaling on a fixed stream, against values worked out by hand from the rule in reward_scaling.h:
// clip to +-5, merge the step's clipped rewards into (mean 0, var 1, count 1e-4), divide by sqrt(var) + 1e-8.
#include "ppo/reward_scaling.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gridppo::ppo {
namespace {

TEST(RewardScalingTest, FirstStepByHand) {
  // Clipped (5, -2): batch mean 1.5, batch var 12.25. Merged with the prior (0, 1, 1e-4):
  // var = (1e-4 * 1 + 2 * 12.25 + 1.5^2 * 1e-4 * 2 / 2.0001) / 2.0001.
  RewardScaler scaler(2, 5.0);
  const float r[2] = {10.0f, -2.0f};
  float out[2];
  scaler.Scale(r, out);
  const double var = (1e-4 + 2 * 12.25 + 2.25 * 1e-4 * 2 / 2.0001) / 2.0001;
  EXPECT_DOUBLE_EQ(scaler.rms().var()[0], var);
  EXPECT_FLOAT_EQ(out[0], static_cast<float>(5.0 / (std::sqrt(var) + 1e-8)));
  EXPECT_FLOAT_EQ(out[1], static_cast<float>(-2.0 / (std::sqrt(var) + 1e-8)));
}

TEST(RewardScalingTest, FixedStream) {
  RewardScaler scaler(2, 5.0);
  const float stream[4][2] = {{10.0f, -2.0f}, {0.0f, 3.0f}, {-7.5f, 0.5f}, {1.0f, 1.0f}};
  // Worked out in float64 from the rule above.
  const double expected[4][2] = {{1.42859766329565, -0.57143906531826},
                                 {0.0, 1.1141797088647956},
                                 {-1.5445781300568644, 0.15445781300568645},
                                 {0.3543346931916751, 0.3543346931916751}};
  const double expected_var[4] = {12.249550016874437, 7.249900001093758, 10.479009724820559, 7.96475908305968};
  for (int t = 0; t < 4; ++t) {
    float out[2];
    scaler.Scale(stream[t], out);
    EXPECT_NEAR(scaler.rms().var()[0], expected_var[t], 1e-12 * expected_var[t]) << "step " << t;
    for (int e = 0; e < 2; ++e) EXPECT_FLOAT_EQ(out[e], static_cast<float>(expected[t][e])) << "step " << t;
  }
}

TEST(RewardScalingTest, FrozenScalingDoesNotUpdate) {
  RewardScaler scaler(1, 5.0);
  const float r[1] = {4.0f};
  float out[1];
  scaler.Scale(r, out);
  const double count = scaler.rms().count();
  scaler.ScaleFrozen(r, out, 1);
  EXPECT_EQ(scaler.rms().count(), count);
  scaler.set_training(false);
  scaler.Scale(r, out);
  EXPECT_EQ(scaler.rms().count(), count);
}

TEST(RewardScalingTest, ClipsBeforeTheStatistics) {
  // 1000 and 5 must give identical statistics and outputs once clipped to 5.
  RewardScaler a(1, 5.0), b(1, 5.0);
  const float big[1] = {1000.0f}, five[1] = {5.0f};
  float out_a[1], out_b[1];
  a.Scale(big, out_a);
  b.Scale(five, out_b);
  EXPECT_EQ(out_a[0], out_b[0]);
  EXPECT_EQ(a.rms().var(), b.rms().var());
}

}  // namespace
}  // namespace gridppo::ppo
