// Step kernels and BatchedEnv: Minigrid action semantics, auto-reset with terminal obs, explicit resets,
// determinism across thread counts and block sizes, and bit-exact resume from exported state.
#include <gtest/gtest.h>

#include <Random123/philox.h>

#include <cstring>
#include <iomanip>
#include <vector>

#include "engine/actions.h"
#include "engine/batched_env.h"
#include "engine/parallel_for.h"
#include "engine/obs_encoder.h"
#include "engine/obs_encoder_impl.h"
#include "engine/shortest_path.h"

namespace gridppo::engine {
namespace {

// Deterministic pseudo-random actions for step t (test-local stream, not a production domain).
std::vector<uint8_t> RandomActions(int n, uint64_t t) {
  std::vector<uint8_t> a(n);
  r123::Philox4x32 rng;
  for (int e = 0; e < n; ++e) {
    const auto w = rng({{static_cast<uint32_t>(t), static_cast<uint32_t>(e), 77, 0}}, {{1, 2}});
    a[e] = static_cast<uint8_t>(w[0] % kNumActions);
  }
  return a;
}

std::vector<uint8_t> ObsOf(const BatchedEnv& env, int e) {
  auto s = env.obs(e);
  return {s.begin(), s.end()};
}

void StepOne(BatchedEnv& env, uint8_t a) { env.Step(std::span<const uint8_t>(&a, 1)); }

TEST(Step, TurnsMoveAndNoOpActionsFollowMinigrid) {
  BatchedEnv env(EnvConfig{}, 1, 3);
  env.SetLayout(0, EmptyLayout(10));
  StepOne(env, kLeft);
  EXPECT_EQ(env.agent_dir(0), 3);
  StepOne(env, kForward);  // facing up into the border wall: blocked
  EXPECT_EQ(env.agent_x(0), 1);
  EXPECT_EQ(env.agent_y(0), 1);
  StepOne(env, kRight);
  StepOne(env, kRight);
  EXPECT_EQ(env.agent_dir(0), 1);
  StepOne(env, kForward);
  EXPECT_EQ(env.agent_y(0), 2);
  for (uint8_t a : {kPickup, kDrop, kToggle, kDone}) {
    const auto before = ObsOf(env, 0);
    StepOne(env, a);
    EXPECT_EQ(ObsOf(env, 0), before);
    EXPECT_EQ(env.agent_x(0), 1);
    EXPECT_EQ(env.agent_y(0), 2);
    EXPECT_EQ(env.agent_dir(0), 1);
    EXPECT_EQ(env.reward()[0], 0.0);
  }
  EXPECT_EQ(env.step_count(0), 9);  // no-ops still count
}

// Minigrid's 1 - 0.9 * (step_count / max_steps), rounded after every operation as Python does: the volatile keeps
// the compiler from fusing the product into the subtraction here, so this is the reference the kernel must match.
double MinigridReward(int step, int max_steps) {
  volatile double scaled = 0.9 * (static_cast<double>(step) / static_cast<double>(max_steps));
  return 1.0 - scaled;
}

TEST(Step, GoalRewardIsMinigridsDoubleBitForBitAtEveryStepCount) {
  const EnvConfig c;  // RobotToExit 10x10
  const int max_steps = c.MaxSteps();
  ASSERT_EQ(max_steps, 400);
  BatchedEnv env(c, 1, 5);
  int mismatches = 0, episodes = 0;
  for (int t = 15; t <= max_steps; ++t, ++episodes) {
    env.SetLayout(0, EmptyLayout(10));
    for (int k = 0; k < t - 15; ++k) StepOne(env, kDone);  // spend steps in place
    for (int k = 0; k < 7; ++k) StepOne(env, kForward);
    StepOne(env, kRight);
    for (int k = 0; k < 7; ++k) StepOne(env, kForward);
    ASSERT_EQ(env.terminated()[0], 1) << "t=" << t;
    const double want = MinigridReward(t, max_steps);
    if (env.reward()[0] != want) {
      ++mismatches;
      ADD_FAILURE() << std::setprecision(17) << "goal at step " << t << ": " << env.reward()[0]
                    << ", Minigrid gives " << want;
    }
  }
  EXPECT_EQ(episodes, 386);
  EXPECT_EQ(mismatches, 0);
}

TEST(Step, GoalGivesRewardTerminalObsAndAutoReset) {
  EnvConfig c;
  const uint64_t seed = 11;
  BatchedEnv env(c, 3, seed, /*block_size=*/2);
  for (int e = 0; e < 3; ++e) env.SetLayout(e, EmptyLayout(10));
  const auto env2_obs = ObsOf(env, 2);
  // Shortest path on the open grid: 7 forward, right, 7 forward; env 2 only turns left.
  std::vector<uint8_t> plan;
  for (int k = 0; k < 7; ++k) plan.push_back(kForward);
  plan.push_back(kRight);
  for (int k = 0; k < 7; ++k) plan.push_back(kForward);
  for (size_t k = 0; k < plan.size(); ++k) {
    std::vector<uint8_t> a = {plan[k], plan[k], kLeft};
    if (k == plan.size() - 1) a[1] = kDone;  // env 1 stops one short of the goal
    env.Step(a);
    if (k + 1 < plan.size()) {
      ASSERT_EQ(env.terminated()[0], 0);
    }
  }
  EXPECT_EQ(env.terminated()[0], 1);
  EXPECT_EQ(env.truncated()[0], 0);
  EXPECT_DOUBLE_EQ(env.reward()[0], 1.0 - 0.9 * (15.0 / 400.0));
  EXPECT_DOUBLE_EQ(env.episode_return()[0], 0.96625);
  EXPECT_EQ(env.episode_length()[0], 15);
  // Terminal obs: the agent on the goal facing down; its own cell still reads empty.
  GridBatch ref(c, 1, 0);
  ref.SetEnvLayout(0, EmptyLayout(10));
  ref.agent_x[0] = 8;
  ref.agent_y[0] = 8;
  ref.agent_dir[0] = 1;
  std::vector<uint8_t> want(c.ObsSize());
  EncodeObsReference(ref, 0, want.data());
  EXPECT_EQ(std::vector<uint8_t>(env.terminal_obs().begin(), env.terminal_obs().begin() + c.ObsSize()), want);
  EXPECT_EQ(want[81], 1);
  // Auto-reset: the returned obs is the first obs of episode 1 on the generated layout.
  EXPECT_EQ(env.episode_index(0), 1u);
  EXPECT_EQ(env.step_count(0), 0);
  EXPECT_EQ(env.layout(0), GenerateLayout(c, seed, 0, 1));
  BatchedEnv fresh(c, 1, seed);
  GridBatch next(c, 1, seed);
  next.SetEnvLayout(0, GenerateLayout(c, seed, 0, 1));
  std::vector<uint8_t> first(c.ObsSize());
  EncodeObs(next, 0, first.data());
  EXPECT_EQ(ObsOf(env, 0), first);
  // Untouched neighbours.
  EXPECT_EQ(env.terminated()[1], 0);
  EXPECT_EQ(env.agent_x(1), 8);
  EXPECT_EQ(env.agent_y(1), 7);
  EXPECT_EQ(env.episode_index(1), 0u);
  EXPECT_EQ(ObsOf(env, 2)[81], env2_obs[81]);
  EXPECT_EQ(env.episode_index(2), 0u);
}

TEST(Step, TruncationAtMaxStepsAutoResets) {
  EnvConfig c;
  c.max_steps = 5;
  BatchedEnv env(c, 2, 4);
  for (int k = 1; k <= 5; ++k) {
    env.Step(std::vector<uint8_t>{kLeft, kPickup});
    EXPECT_EQ(env.truncated()[0], k == 5);
    EXPECT_EQ(env.truncated()[1], k == 5);
    EXPECT_EQ(env.terminated()[0], 0);
  }
  EXPECT_EQ(env.episode_length()[0], 5);
  EXPECT_EQ(env.episode_return()[0], 0.0);
  EXPECT_EQ(env.episode_index(0), 1u);
  EXPECT_EQ(env.agent_dir(0), 0);  // reset pose
  // Terminal obs was taken facing up (5 left turns from right = up).
  GridBatch ref(c, 1, 4);
  ref.SetEnvLayout(0, GenerateLayout(c, 4, 0, 0));
  ref.agent_dir[0] = 3;
  std::vector<uint8_t> want(c.ObsSize());
  EncodeObsReference(ref, 0, want.data());
  EXPECT_EQ(std::vector<uint8_t>(env.terminal_obs().begin(), env.terminal_obs().begin() + c.ObsSize()), want);
}

TEST(Step, GoalOnTheLastStepIsTerminatedAndTruncated) {
  EnvConfig c;
  c.max_steps = 15;
  BatchedEnv env(c, 1, 4);
  env.SetLayout(0, EmptyLayout(10));
  for (int k = 0; k < 7; ++k) StepOne(env, kForward);
  StepOne(env, kRight);
  for (int k = 0; k < 7; ++k) StepOne(env, kForward);
  EXPECT_EQ(env.terminated()[0], 1);
  EXPECT_EQ(env.truncated()[0], 1);
  EXPECT_DOUBLE_EQ(env.reward()[0], 1.0 - 0.9 * (15.0 / 15.0));
}

TEST(BatchedEnv, ResetEnvsStartsTheNextEpisodeOfChosenEnvsOnly) {
  EnvConfig c;
  c.wall_prob = 0.3;
  BatchedEnv env(c, 4, 21);
  env.Step(std::vector<uint8_t>(4, kRight));
  const int chosen[] = {1, 3};
  env.ResetEnvs(chosen);
  EXPECT_EQ(env.episode_index(0), 0u);
  EXPECT_EQ(env.episode_index(1), 1u);
  EXPECT_EQ(env.episode_index(3), 1u);
  EXPECT_EQ(env.agent_dir(0), 1);
  EXPECT_EQ(env.agent_dir(1), 0);
  EXPECT_EQ(env.step_count(1), 0);
  EXPECT_EQ(env.layout(3), GenerateLayout(c, 21, 3, 1));
  EXPECT_EQ(env.layout(0), GenerateLayout(c, 21, 0, 0));
  env.Reset();
  EXPECT_EQ(env.episode_index(3), 0u);
  EXPECT_EQ(env.layout(3), GenerateLayout(c, 21, 3, 0));
}

// FNV-1a over every output of every step: the whole obs stream, rewards, flags and terminal obs.
uint64_t RunHash(const EnvConfig& c, int n, int block, int threads, int steps) {
  WorkerArena arena(threads);  // the seam the engine loops on, so TSan builds honour the thread count
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* p, size_t bytes) {
    const auto* b = static_cast<const uint8_t*>(p);
    for (size_t i = 0; i < bytes; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  arena.Execute([&] {
    BatchedEnv env(c, n, 99, block);
    mix(env.obs().data(), env.obs().size());
    for (int t = 0; t < steps; ++t) {
      env.Step(RandomActions(n, t));
      mix(env.obs().data(), env.obs().size());
      mix(env.reward().data(), env.reward().size_bytes());
      mix(env.terminated().data(), n);
      mix(env.truncated().data(), n);
      for (int e = 0; e < n; ++e) {
        if (env.terminated()[e] | env.truncated()[e]) mix(env.terminal_obs().data() + e * env.obs_size(), env.obs_size());
      }
    }
  });
  return h;
}

TEST(BatchedEnv, SameSeedSameStreamAcrossThreadsAndBlockSizes) {
  for (bool see_through : {true, false}) {
    EnvConfig c;
    c.wall_prob = 0.2;
    c.max_steps = 40;  // many auto-resets
    c.see_through_walls = see_through;
    const uint64_t base = RunHash(c, 300, 256, 1, 120);
    EXPECT_EQ(RunHash(c, 300, 256, 2, 120), base);
    EXPECT_EQ(RunHash(c, 300, 1, 2, 120), base);
    EXPECT_EQ(RunHash(c, 300, 7, 2, 120), base);
    EXPECT_EQ(RunHash(c, 300, 1000, 1, 120), base);
    c.wall_prob = 0.21;
    EXPECT_NE(RunHash(c, 300, 256, 1, 120), base);  // the hash does see the stream
  }
}

TEST(BatchedEnv, ExportedStateResumesBitExactly) {
  EnvConfig c;
  c.wall_prob = 0.15;
  c.max_steps = 30;
  BatchedEnv a(c, 50, 5, 16);
  for (int t = 0; t < 47; ++t) a.Step(RandomActions(50, t));
  std::vector<std::vector<std::byte>> saved;
  for (const StateColumn& col : a.StateColumns()) saved.emplace_back(col.bytes.begin(), col.bytes.end());
  BatchedEnv b(c, 50, 5, 16);
  auto cols = b.StateColumns();
  ASSERT_EQ(cols.size(), saved.size());
  for (size_t i = 0; i < cols.size(); ++i) {
    ASSERT_EQ(cols[i].bytes.size(), saved[i].size()) << cols[i].name;
    std::memcpy(cols[i].bytes.data(), saved[i].data(), saved[i].size());
  }
  EXPECT_TRUE(std::equal(a.obs().begin(), a.obs().end(), b.obs().begin()));
  for (int t = 47; t < 150; ++t) {
    const auto acts = RandomActions(50, t);
    a.Step(acts);
    b.Step(acts);
    ASSERT_TRUE(std::equal(a.obs().begin(), a.obs().end(), b.obs().begin())) << t;
    ASSERT_TRUE(std::equal(a.reward().begin(), a.reward().end(), b.reward().begin())) << t;
    ASSERT_TRUE(std::equal(a.truncated().begin(), a.truncated().end(), b.truncated().begin())) << t;
  }
}

TEST(ObsEncoder, FastEncoderMatchesReferenceEverywhere) {
  r123::Philox4x32 rng;
  int checked = 0;
  for (int size = EnvConfig::kMinSize; size <= EnvConfig::kMaxSize; ++size) {
    for (int view = EnvConfig::kMinViewSize; view <= EnvConfig::kMaxViewSize; view += 2) {
      for (bool see_through : {true, false}) {
        EnvConfig c;
        c.size = size;
        c.view_size = view;
        c.wall_prob = 0.3;
        c.see_through_walls = see_through;
        GridBatch b(c, 1, 0);
        for (int rep = 0; rep < 20; ++rep) {
          b.SetEnvLayout(0, GenerateLayout(c, 3, size * 100 + view, rep));
          const auto w = rng({{static_cast<uint32_t>(size), static_cast<uint32_t>(view), static_cast<uint32_t>(rep),
                               see_through}},
                             {{9, 9}});
          b.agent_x[0] = static_cast<uint8_t>(1 + w[0] % (size - 2));
          b.agent_y[0] = static_cast<uint8_t>(1 + w[1] % (size - 2));
          b.agent_dir[0] = static_cast<uint8_t>(w[2] % 4);
          std::vector<uint8_t> fast(c.ObsSize()), ref(c.ObsSize());
          EncodeObs(b, 0, fast.data());
          EncodeObsReference(b, 0, ref.data());
          ASSERT_EQ(fast, ref) << "size " << size << " view " << view << " see_through " << see_through;
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 12 * 5 * 2 * 20);
}

// Every pose, the goal cell and wall cells included (the terminal obs has the agent on the goal; the encoder takes
// the agent's own cell out of the wall bits rather than patching it), in every direction, with and without occlusion.
template <typename Encode>
void ExpectMatchesReferenceAtEveryPose(Encode encode) {
  for (int view : {3, 5, 7, 9}) {
    for (bool see_through : {true, false}) {
      EnvConfig c;
      c.view_size = view;
      c.wall_prob = 0.35;
      c.see_through_walls = see_through;
      GridBatch b(c, 1, 0);
      for (int layout = 0; layout < 3; ++layout) {
        b.SetEnvLayout(0, GenerateLayout(c, 5, view, layout));
        for (int y = 1; y < c.size - 1; ++y) {
          for (int x = 1; x < c.size - 1; ++x) {
            for (int dir = 0; dir < 4; ++dir) {
              b.agent_x[0] = static_cast<uint8_t>(x);
              b.agent_y[0] = static_cast<uint8_t>(y);
              b.agent_dir[0] = static_cast<uint8_t>(dir);
              std::vector<uint8_t> fast(c.ObsSize()), ref(c.ObsSize());
              encode(b, fast.data());
              EncodeObsReference(b, 0, ref.data());
              ASSERT_EQ(fast, ref) << "view " << view << " see_through " << see_through << " layout " << layout
                                   << " pose " << x << "," << y << "," << dir;
            }
          }
        }
      }
    }
  }
}

// EncodeObs: the bit-shuffle encoder for views up to 7 where the build has it, else the table one.
TEST(ObsEncoder, FastEncoderMatchesReferenceAtEveryPose) {
  ExpectMatchesReferenceAtEveryPose([](const GridBatch& b, uint8_t* out) { EncodeObs(b, 0, out); });
}

// The table encoder, which builds without AVX-512 BITALG run it, stays under test where EncodeObs does not use it.
TEST(ObsEncoder, TableEncoderMatchesReferenceAtEveryPose) {
  ExpectMatchesReferenceAtEveryPose([](const GridBatch& b, uint8_t* out) {
    detail::DispatchViewSize(b.config.view_size, [&](auto v) {
      detail::EncodeObsCoreTable<decltype(v)::value>(b.RowMasks(0), b.ColumnMasks(0), b.agent_x[0], b.agent_y[0],
                                                     b.agent_dir[0], b.config.size - 2, b.config.see_through_walls,
                                                     out);
    });
  });
}

// The bit-shuffle encoder by itself, so that a dispatch falling back to the table one cannot hide it.
TEST(ObsEncoder, BitShuffleEncoderMatchesReferenceAtEveryPose) {
#if defined(GRIDPPO_OBS_ENCODER_BITS)
  ExpectMatchesReferenceAtEveryPose([](const GridBatch& b, uint8_t* out) {
    detail::DispatchViewSize(b.config.view_size, [&](auto v) {
      constexpr int kV = decltype(v)::value;
      if constexpr (kV <= 7) {
        detail::EncodeObsCoreBits<kV>(b.RowMasks(0), b.ColumnMasks(0), b.agent_x[0], b.agent_y[0], b.agent_dir[0],
                                      b.config.size - 2, b.config.see_through_walls, out);
      } else {
        EncodeObsReference(b, 0, out);  // views 9 and 11 take the table encoder, tested above
      }
    });
  });
#else
  GTEST_SKIP() << "the bit-shuffle encoder is not built here (no AVX-512 BITALG target)";
#endif
}

TEST(Memory, SixtyFiveThousandEnvsFitInSixtyFourMiB) {
  BatchedEnv env(EnvConfig{}, 65536, 1);
  EXPECT_LT(env.MemoryBytes(), size_t{64} << 20);
}

}  // namespace
}  // namespace gridppo::engine
