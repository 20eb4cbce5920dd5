// GAE and the timeout bootstrap against SB3 2.3.2's RolloutBuffer and PPO.collect_rollouts (reference/gae.json).
#include "ppo/gae.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "reference_data.h"

namespace gridppo::ppo {
namespace {

using refdata::Floats;
using refdata::LoadReference;

std::vector<std::uint8_t> Flags(const nlohmann::json& j) {
  std::vector<std::uint8_t> out;
  for (const auto& row : j) {
    if (row.is_array()) {
      for (const auto& v : row) out.push_back(v.is_boolean() ? v.get<bool>() : v.get<double>() != 0.0);
    } else {
      out.push_back(row.is_boolean() ? row.get<bool>() : row.get<double>() != 0.0);
    }
  }
  return out;
}

TEST(GaeTest, MatchesSb3RolloutBufferBitForBit) {
  const nlohmann::json ref = LoadReference("gae.json");
  ASSERT_EQ(ref["gae_cases"].size(), 2u);
  for (const auto& c : ref["gae_cases"]) {
    const int T = c["buffer_size"], N = c["n_envs"];
    const std::vector<float> rewards = Floats(c["rewards"]), values = Floats(c["values"]);
    const std::vector<std::uint8_t> starts = Flags(c["episode_starts"]), dones = Flags(c["dones"]);
    ASSERT_EQ(rewards.size(), static_cast<size_t>(T * N));
    std::vector<float> adv(T * N), ret(T * N);
    ComputeGae(T, N, rewards.data(), values.data(), starts.data(), Floats(c["last_values"]).data(), dones.data(),
               c["gamma"], c["gae_lambda"], adv.data(), ret.data());
    EXPECT_EQ(adv, Floats(c["advantages"])) << c["name"];
    EXPECT_EQ(ret, Floats(c["returns"])) << c["name"];
  }
}

TEST(GaeTest, TimeoutBootstrapAndGaeMatchCollectRollouts) {
  const nlohmann::json ref = LoadReference("gae.json");
  ASSERT_EQ(ref["timeout_cases"].size(), 2u);
  for (const auto& c : ref["timeout_cases"]) {
    const int T = c["n_steps"], N = c["n_envs"];
    const double gamma = c["gamma"];
    std::vector<float> rewards, values;
    std::vector<std::uint8_t> starts;
    int adjusted = 0;
    for (const auto& step : c["steps"]) {
      for (int e = 0; e < N; ++e) {
        const auto& env = step["per_env"][e];
        float r = static_cast<float>(env["reward_from_env"].get<double>());
        if (!env["terminal_value"].is_null()) {
          ASSERT_TRUE(env["timelimit_truncated"].get<bool>());
          r = BootstrapTimeout(r, static_cast<float>(env["terminal_value"].get<double>()), gamma);
          ++adjusted;
        }
        EXPECT_EQ(r, static_cast<float>(env["reward_in_buffer"].get<double>()))
            << c["name"] << " step " << step["step"] << " env " << e;
        rewards.push_back(r);
        values.push_back(static_cast<float>(step["values_in_buffer"][e].get<double>()));
        starts.push_back(step["episode_starts_in_buffer"][e].get<double>() != 0.0);
      }
    }
    EXPECT_EQ(adjusted, c["n_adjusted"].get<int>());
    std::vector<float> adv(T * N), ret(T * N);
    ComputeGae(T, N, rewards.data(), values.data(), starts.data(), Floats(c["last_values"]).data(),
               Flags(c["dones_at_end"]).data(), gamma, c["gae_lambda"], adv.data(), ret.data());
    EXPECT_EQ(adv, Floats(c["advantages"])) << c["name"];
    EXPECT_EQ(ret, Floats(c["returns"])) << c["name"];
  }
}

TEST(GaeTest, BootstrapRoundsTheProductBeforeTheSum) {
  // The float64 formula r + 0.99 * V differs in the last bit for this reference case; the float32 one must not.
  const nlohmann::json ref = LoadReference("gae.json");
  int checked = 0;
  for (const auto& c : ref["timeout_cases"]) {
    for (const auto& step : c["steps"]) {
      for (const auto& env : step["per_env"]) {
        if (env["terminal_value"].is_null()) continue;
        const float got = BootstrapTimeout(static_cast<float>(env["reward_from_env"].get<double>()),
                                           static_cast<float>(env["terminal_value"].get<double>()), 0.99);
        EXPECT_EQ(got, static_cast<float>(env["adjusted_float32_ops"].get<double>()));
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 6);
}

TEST(GaeTest, EnvBlocksAreIndependent) {
  // 130 envs cross two block boundaries; each column must equal the same column computed alone.
  const int T = 5, N = 130;
  std::vector<float> rewards(T * N), values(T * N), last(N);
  std::vector<std::uint8_t> starts(T * N), dones(N);
  for (int i = 0; i < T * N; ++i) {
    rewards[i] = static_cast<float>((i * 37) % 11) * 0.1f - 0.3f;
    values[i] = static_cast<float>((i * 13) % 7) * 0.05f;
    starts[i] = (i * 7) % 5 == 0;
  }
  for (int e = 0; e < N; ++e) {
    last[e] = 0.01f * static_cast<float>(e % 9);
    dones[e] = e % 3 == 0;
  }
  std::vector<float> adv(T * N), ret(T * N);
  ComputeGae(T, N, rewards.data(), values.data(), starts.data(), last.data(), dones.data(), 0.99, 0.95, adv.data(),
             ret.data());
  for (int e : {0, 63, 64, 65, 129}) {
    std::vector<float> r1(T), v1(T), a1(T), ret1(T);
    std::vector<std::uint8_t> s1(T);
    for (int t = 0; t < T; ++t) {
      r1[t] = rewards[t * N + e];
      v1[t] = values[t * N + e];
      s1[t] = starts[t * N + e];
    }
    ComputeGae(T, 1, r1.data(), v1.data(), s1.data(), &last[e], &dones[e], 0.99, 0.95, a1.data(), ret1.data());
    for (int t = 0; t < T; ++t) {
      EXPECT_EQ(adv[t * N + e], a1[t]) << "t " << t << " env " << e;
      EXPECT_EQ(ret[t * N + e], ret1[t]);
    }
  }
}

}  // namespace
}  // namespace gridppo::ppo
