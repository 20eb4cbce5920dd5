// VecNormalize against SB3 2.3.2's own numbers (reference/vecnormalize.json): both 50-step sequences, every step,
// every statistic, bit for bit.
#include "ppo/vec_normalize.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "reference_data.h"

namespace gridppo::ppo {
namespace {

using refdata::Doubles;
using refdata::Floats;
using refdata::LoadReference;

NormConfig ReferenceNormConfig(const nlohmann::json& cfg) {
  NormConfig norm;
  norm.norm_obs = cfg["norm_obs"];
  norm.norm_reward = cfg["norm_reward"];
  norm.clip_obs = cfg["clip_obs"];
  norm.clip_reward = cfg["clip_reward"];
  norm.epsilon = cfg["epsilon"];
  return norm;
}

void ExpectStats(const VecNormalize& vn, const nlohmann::json& expected, const std::string& where) {
  EXPECT_EQ(vn.obs_rms().mean(), Doubles(expected["obs_rms_mean"])) << where;
  EXPECT_EQ(vn.obs_rms().var(), Doubles(expected["obs_rms_var"])) << where;
  EXPECT_EQ(vn.obs_rms().count(), expected["obs_rms_count"].get<double>()) << where;
  EXPECT_EQ(vn.ret_rms().mean()[0], expected["ret_rms_mean"].get<double>()) << where;
  EXPECT_EQ(vn.ret_rms().var()[0], expected["ret_rms_var"].get<double>()) << where;
  EXPECT_EQ(vn.ret_rms().count(), expected["ret_rms_count"].get<double>()) << where;
  EXPECT_EQ(vn.returns(), Doubles(expected["returns"])) << where;
}

TEST(VecNormalizeTest, MatchesSb3BitForBitOnBothSequences) {
  const nlohmann::json ref = LoadReference("vecnormalize.json");
  const int n_envs = ref["config"]["n_envs"];
  const int dim = ref["config"]["obs_shape"][0];
  ASSERT_EQ(ref["sequences"].size(), 2u);
  int terminal_checked = 0;
  int terminal_clipped = 0;
  for (const auto& seq : ref["sequences"]) {
    const std::string name = seq["name"];
    VecNormalize vn(dim, n_envs, ReferenceNormConfig(ref["config"]), ref["config"]["gamma"]);
    ExpectStats(vn, seq["initial"], name + " initial");

    std::vector<float> out(static_cast<size_t>(n_envs) * dim);
    vn.OnReset(Floats(seq["after_reset"]["obs_raw"]).data(), out.data());
    EXPECT_EQ(out, Floats(seq["after_reset"]["obs_normalized"])) << name << " reset";
    ExpectStats(vn, seq["after_reset"], name + " after reset");

    ASSERT_EQ(seq["steps"].size(), 50u);
    for (const auto& step : seq["steps"]) {
      const std::string where = name + " step " + std::to_string(step["step"].get<int>());
      std::vector<std::uint8_t> dones;
      for (bool d : step["dones"]) dones.push_back(d);
      std::vector<float> rewards_out(n_envs);
      vn.OnStep(Floats(step["obs_raw"]).data(), Floats(step["rewards_raw"]).data(), dones.data(), out.data(),
                rewards_out.data());
      EXPECT_EQ(out, Floats(step["obs_normalized"])) << where;
      EXPECT_EQ(rewards_out, Floats(step["rewards_normalized"])) << where;
      ExpectStats(vn, step, where);
      for (int e = 0; e < n_envs; ++e) {
        if (step["terminal_obs_raw"][e].is_null()) continue;
        std::vector<float> terminal(dim);
        vn.NormalizeObs(Floats(step["terminal_obs_raw"][e]).data(), terminal.data(), 1);
        EXPECT_EQ(terminal, Floats(step["terminal_obs_normalized"][e])) << where << " terminal env " << e;
        for (bool c : step["terminal_obs_clipped"][e]) terminal_clipped += c;
        ++terminal_checked;
      }
    }
  }
  // The reference's clipping cases really were exercised (2 clipped terminal entries per sequence).
  EXPECT_EQ(terminal_clipped, 4);
  EXPECT_GT(terminal_checked, 8);
}

TEST(VecNormalizeTest, FrozenStatsDoNotMoveButReturnsStillReset) {
  NormConfig norm;
  VecNormalize vn(2, 2, norm, 0.99);
  const float obs[4] = {1, 2, 3, 4};
  float out[4];
  vn.OnReset(obs, out);
  const VecNormalizeState before = vn.ExportState();
  vn.set_training(false);
  const float rewards[2] = {1.0f, 2.0f};
  const std::uint8_t dones[2] = {1, 0};
  float r_out[2];
  vn.OnStep(obs, rewards, dones, out, r_out);
  EXPECT_EQ(vn.obs_rms().mean(), before.obs_mean);
  EXPECT_EQ(vn.obs_rms().count(), before.obs_count);
  EXPECT_EQ(vn.ret_rms().count(), before.ret_count);
  // Frozen: ret_var is still the prior 1, so rewards pass through unchanged (1 / f32(sqrt(1 + 1e-8)) == 1).
  EXPECT_EQ(r_out[0], 1.0f);
  EXPECT_EQ(r_out[1], 2.0f);
}

TEST(VecNormalizeTest, SwitchesOffPassValuesThrough) {
  NormConfig norm;
  norm.norm_obs = false;
  norm.norm_reward = false;
  VecNormalize vn(3, 1, norm, 0.99);
  const float obs[3] = {5, -7, 100};
  float out[3];
  vn.OnReset(obs, out);
  EXPECT_EQ(std::vector<float>(out, out + 3), std::vector<float>(obs, obs + 3));
  EXPECT_EQ(vn.obs_rms().count(), RunningMeanStd::kInitialCount);  // norm_obs off: no obs stats
  const float reward[1] = {50.0f};
  const std::uint8_t done[1] = {0};
  float r_out[1];
  vn.OnStep(obs, reward, done, out, r_out);
  EXPECT_EQ(r_out[0], 50.0f);
  EXPECT_EQ(vn.returns()[0], 50.0);  // SB3 keeps the return stats while training even with norm_reward off
}

TEST(VecNormalizeTest, ExportImportRoundTripsAndContinuesIdentically) {
  NormConfig norm;
  VecNormalize a(2, 2, norm, 0.99);
  const float obs0[4] = {0, 1, 2, 3};
  const float obs1[4] = {4, -1, 0.5f, 3};
  const float rewards[2] = {0.25f, -1.0f};
  const std::uint8_t dones[2] = {0, 1};
  float out[4], r_out[2];
  a.OnReset(obs0, out);
  a.OnStep(obs1, rewards, dones, out, r_out);

  VecNormalize b(2, 2, norm, 0.99);
  b.ImportState(a.ExportState());
  float out_a[4], out_b[4], r_a[2], r_b[2];
  a.OnStep(obs0, rewards, dones, out_a, r_a);
  b.OnStep(obs0, rewards, dones, out_b, r_b);
  EXPECT_EQ(std::vector<float>(out_a, out_a + 4), std::vector<float>(out_b, out_b + 4));
  EXPECT_EQ(std::vector<float>(r_a, r_a + 2), std::vector<float>(r_b, r_b + 2));
  EXPECT_EQ(a.returns(), b.returns());

  VecNormalize wrong(2, 3, norm, 0.99);
  EXPECT_THROW(wrong.ImportState(a.ExportState()), std::invalid_argument);
}

// The SB3 sequences have 5 dims; the presets have 147, where the vectorized paths run. Their bits must be the plain
// per-dim formulas': the stats as if each column were its own one-dim stream (three rows sum the same way
// pairwise or row by row), the output as clip((x - mean) / sqrt(var + eps)) in double, rounded to float.
TEST(VecNormalizeTest, WideObservationsFollowThePerDimFormulasBitwise) {
  constexpr int kDim = 147, kEnvs = 3;
  NormConfig cfg;
  cfg.clip_obs = 1.5;  // small enough that some entries clip
  VecNormalize vn(kDim, kEnvs, cfg, 0.99);
  std::vector<RunningMeanStd> columns(kDim, RunningMeanStd(1));
  std::mt19937 gen(3);
  std::uniform_int_distribution<int> cell(0, 10);
  std::vector<float> obs(kEnvs * kDim), out(obs.size()), col(kEnvs), rewards(kEnvs, 1.0f), rewards_out(kEnvs);
  const std::vector<std::uint8_t> dones(kEnvs, 0);
  int clipped = 0;
  for (int step = 0; step < 20; ++step) {
    for (float& x : obs) x = static_cast<float>(cell(gen));
    vn.OnStep(obs.data(), rewards.data(), dones.data(), out.data(), rewards_out.data());
    for (int d = 0; d < kDim; ++d) {
      for (int e = 0; e < kEnvs; ++e) col[e] = obs[e * kDim + d];
      columns[d].Update(col.data(), kEnvs, 1);
      ASSERT_EQ(std::memcmp(&vn.obs_rms().mean()[d], &columns[d].mean()[0], sizeof(double)), 0) << "mean " << d;
      ASSERT_EQ(std::memcmp(&vn.obs_rms().var()[d], &columns[d].var()[0], sizeof(double)), 0) << "var " << d;
      for (int e = 0; e < kEnvs; ++e) {
        const double z = (static_cast<double>(obs[e * kDim + d]) - columns[d].mean()[0]) /
                         std::sqrt(columns[d].var()[0] + cfg.epsilon);
        const float want = static_cast<float>(std::clamp(z, -cfg.clip_obs, cfg.clip_obs));
        clipped += std::fabs(z) > cfg.clip_obs;
        ASSERT_EQ(std::memcmp(&out[e * kDim + d], &want, sizeof(float)), 0) << "step " << step << " env " << e
                                                                             << " dim " << d;
      }
    }
  }
  EXPECT_GT(clipped, 100);
}

}  // namespace
}  // namespace gridppo::ppo
