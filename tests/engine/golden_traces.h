// The golden trace files (reference data the tests trust) -> engine::ParseTraces, and the one comparison of a replay
// with its recording. User trace files go through nn::ReadUserFile in the CLI instead; the engine only parses text.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "engine/trace.h"

namespace gridppo::engine {

inline std::vector<Trace> ReadGoldenTraces(const std::string& path) {
  std::ifstream in(path);
  if (!in) ADD_FAILURE() << "cannot open golden trace file " << path;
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
  }
}

}  // namespace gridppo::engine
