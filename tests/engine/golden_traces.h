// The golden trace files (reference data the tests trust; the suite's are gzipped, read with zlib) ->
// engine::ParseTraces, and the one comparison of a replay with its recording. User trace files go through
// nn::ReadUserFile in the CLI instead; the engine only parses text.
#pragma once

#include <gtest/gtest.h>

#include <zlib.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/batched_env.h"
#include "engine/task_layout.h"
#include "engine/trace.h"

namespace gridppo::engine {

// The whole text of a golden file, inflated when its name ends in .gz.
inline std::string ReadGoldenText(const std::string& path) {
  if (!path.ends_with(".gz")) {
    std::ifstream in(path, std::ios::binary);
    if (!in) ADD_FAILURE() << "cannot open golden trace file " << path;
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) {
    ADD_FAILURE() << "cannot open golden trace file " << path;
    return "";
  }
  std::string text;
  char buf[1 << 16];
  for (int n; (n = gzread(f, buf, sizeof buf)) > 0;) text.append(buf, static_cast<size_t>(n));
  gzclose(f);
  return text;
}

inline std::vector<Trace> ReadGoldenTraces(const std::string& path) {
  std::istringstream in(ReadGoldenText(path));
  return ParseTraces(in);
}

// Every field of every step, exactly: the reward too (Minigrid's double expression, unfused, engine/step.cc), and
// `carrying`, which RobotToExit's traces leave unset.
inline void ExpectStepsMatch(const Trace& t, const std::vector<TraceStep>& got) {
  ASSERT_EQ(got.size(), t.steps.size()) << t.id;
  for (size_t k = 0; k < got.size(); ++k) {
    const TraceStep& want = t.steps[k];
    SCOPED_TRACE(t.id + " step " + std::to_string(k));
    EXPECT_EQ(got[k].obs, want.obs);
    EXPECT_EQ(got[k].x, want.x);
    EXPECT_EQ(got[k].y, want.y);
    EXPECT_EQ(got[k].dir, want.dir);
    EXPECT_EQ(got[k].reward, want.reward);
    EXPECT_EQ(got[k].terminated, want.terminated);
    EXPECT_EQ(got[k].truncated, want.truncated);
    EXPECT_EQ(got[k].carrying, want.carrying);
    EXPECT_EQ(got[k].carries_box, want.carries_box);
    EXPECT_EQ(got[k].carrying_contains, want.carrying_contains);
    EXPECT_EQ(got[k].obstacles, want.obstacles);
  }
}

// The facade (BatchedEnv::Step, auto-reset) on a trace's actions from its initial layout: every step's obs, pose,
// carried flag, reward and flags as recorded, then on the last step the terminal obs, the episode's stats and the
// next episode's generated layout (episode 1 of env 0, seed 7).
inline void ExpectFacadeReplays(const Trace& t) {
  BatchedEnv env(TraceConfig(t), 1, 7);
  env.SetTaskLayout(0, t.initial);
  ASSERT_EQ(std::vector<uint8_t>(env.obs().begin(), env.obs().end()), t.steps[0].obs);
  for (size_t k = 0; k < t.actions.size(); ++k) {
    const uint8_t a = t.actions[k];
    env.Step(std::span<const uint8_t>(&a, 1));
    const TraceStep& want = t.steps[k + 1];
    ASSERT_EQ(env.terminated()[0], want.terminated) << k;
    ASSERT_EQ(env.truncated()[0], want.truncated) << k;
    ASSERT_EQ(env.reward()[0], want.reward) << k;
    if (!(want.terminated || want.truncated)) {
      ASSERT_EQ(std::vector<uint8_t>(env.obs().begin(), env.obs().end()), want.obs) << k;
      ASSERT_EQ(env.agent_x(0), want.x);
      ASSERT_EQ(env.agent_y(0), want.y);
      ASSERT_EQ(env.agent_dir(0), want.dir);
      ASSERT_EQ(env.carrying(0) != kCellEmpty, want.carrying.has_value());
    } else {
      ASSERT_EQ(k + 1, t.actions.size());
      ASSERT_EQ(std::vector<uint8_t>(env.terminal_obs().begin(), env.terminal_obs().end()), want.obs);
      EXPECT_EQ(env.episode_return()[0], want.reward);
      EXPECT_EQ(env.episode_length()[0], static_cast<int>(k + 1));
      EXPECT_EQ(env.episode_index(0), 1u);
      EXPECT_EQ(env.carrying(0), kCellEmpty);
      EXPECT_EQ(env.task_layout(0), GenerateTaskLayout(*t.task, 7, 0, 1));
    }
  }
}

}  // namespace gridppo::engine
