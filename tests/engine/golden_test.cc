// Golden parity: every trace in the golden files -> RunTrace (engine) and BatchedEnv (auto-reset facade) -> every
// field of every step compared with what real Minigrid 2.3.1 recorded.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "engine/batched_env.h"
#include "engine/trace.h"
#include "golden_traces.h"

namespace gridppo::engine {
namespace {

std::vector<Trace> Load(const std::string& name) {
  return ReadGoldenTraces(std::string(GRIDPPO_SHARED_DIR) + "/golden/" + name);
}


TEST(Golden, PublicTracesMatchEveryField) {
  const auto traces = Load("public.jsonl");
  ASSERT_EQ(traces.size(), 42u);
  size_t states = 0;
  for (const Trace& t : traces) {
    EXPECT_FALSE(t.see_through_walls.has_value());
    ExpectStepsMatch(t, RunTrace(t));
    states += t.steps.size();
  }
  EXPECT_EQ(states, 3829u);
}

TEST(Golden, OccludedTracesMatchEveryField) {
  const auto traces = Load("occluded_public.jsonl");
  ASSERT_EQ(traces.size(), 25u);
  int unseen = 0;
  for (const Trace& t : traces) {
    ASSERT_EQ(t.see_through_walls, std::optional<bool>(false));
    ExpectStepsMatch(t, RunTrace(t));
    for (const auto& s : t.steps)
      for (size_t c = 0; c < s.obs.size(); c += 3) unseen += s.obs[c] == 0;
  }
  EXPECT_GT(unseen, 0);  // the mode really occludes
}

// The facade (blocked Step, auto-reset) must give the same states: before the last step the obs stream, and at
// the end the terminal obs plus the first obs of a fresh episode on the env's generated layout.
TEST(Golden, BatchedEnvMatchesTracesWithAutoReset) {
  for (const char* file : {"public.jsonl", "occluded_public.jsonl"}) {
    for (const Trace& t : Load(file)) {
      BatchedEnv env(TraceConfig(t), 1, 7);
      Layout l = EmptyLayout(10);
      for (auto [x, y] : t.walls) l.SetWall(x, y, true);
      env.SetLayout(0, l);
      SCOPED_TRACE(t.id);
      ASSERT_EQ(std::vector<uint8_t>(env.obs().begin(), env.obs().end()), t.steps[0].obs);
      for (size_t k = 0; k < t.actions.size(); ++k) {
        const uint8_t a = t.actions[k];
        env.Step(std::span<const uint8_t>(&a, 1));
        const TraceStep& want = t.steps[k + 1];
        const bool done = want.terminated || want.truncated;
        ASSERT_EQ(env.terminated()[0], want.terminated) << k;
        ASSERT_EQ(env.truncated()[0], want.truncated) << k;
        ASSERT_EQ(env.reward()[0], want.reward) << k;
        if (!done) {
          ASSERT_EQ(std::vector<uint8_t>(env.obs().begin(), env.obs().end()), want.obs) << k;
          ASSERT_EQ(env.agent_x(0), want.x);
          ASSERT_EQ(env.agent_y(0), want.y);
          ASSERT_EQ(env.agent_dir(0), want.dir);
        } else {
          ASSERT_EQ(k + 1, t.actions.size());  // goldens end at the first done
          ASSERT_EQ(std::vector<uint8_t>(env.terminal_obs().begin(), env.terminal_obs().end()), want.obs);
          EXPECT_EQ(env.episode_return()[0], want.reward);
          EXPECT_EQ(env.episode_length()[0], static_cast<int>(k + 1));
          EXPECT_EQ(env.episode_index(0), 1u);
          EXPECT_EQ(env.agent_x(0), 1);
          EXPECT_EQ(env.agent_dir(0), 0);
          EXPECT_EQ(env.layout(0), GenerateLayout(env.config(), 7, 0, 1));
        }
      }
    }
  }
}

// Emitting the parsed traces with the engine's steps gives the golden files back byte for byte.
TEST(Golden, FormatTraceReproducesFilesByteForByte) {
  for (const char* file : {"public.jsonl", "occluded_public.jsonl"}) {
    std::ifstream in(std::string(GRIDPPO_SHARED_DIR) + "/golden/" + file);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      Trace t = ParseTraceLine(line, ++n);
      t.steps = RunTrace(t);
      ASSERT_EQ(FormatTrace(t), line) << file << " line " << n;
    }
    EXPECT_GT(n, 0);
  }
}

}  // namespace
}  // namespace gridppo::engine
