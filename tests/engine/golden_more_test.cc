// Golden parity of the Minigrid tasks: every trace in golden_more/ -> RunTrace (engine) and BatchedEnv (auto-reset
// facade) -> every field of every step, carrying included, compared with what real Minigrid 2.3.1 recorded.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "engine/batched_env.h"
#include "engine/cell.h"
#include "engine/trace.h"
#include "golden_traces.h"

namespace gridppo::engine {
namespace {

struct TaskFile {
  const char* env_id;
  size_t traces;
};
// The per-task trace counts of FORMAT_MORE.md (random, goal, truncation, and lava / interaction traces).
constexpr TaskFile kFiles[] = {{"MiniGrid-Empty-8x8-v0", 7},
                               {"MiniGrid-FourRooms-v0", 7},
                               {"MiniGrid-SimpleCrossingS9N1-v0", 7},
                               {"MiniGrid-LavaGapS7-v0", 9},
                               {"MiniGrid-DoorKey-8x8-v0", 9}};

std::string PathOf(const char* env_id) {
  return std::string(GRIDPPO_SHARED_DIR) + "/golden_more/" + env_id + "_public.jsonl";
}


TEST(GoldenMore, EveryTaskTraceMatchesEveryField) {
  size_t states = 0, carried = 0, lava_ends = 0;
  for (const TaskFile& f : kFiles) {
    const auto traces = ReadGoldenTraces(PathOf(f.env_id));
    ASSERT_EQ(traces.size(), f.traces) << f.env_id;
    for (const Trace& t : traces) {
      ASSERT_TRUE(t.task.has_value());
      EXPECT_EQ(TaskName(*t.task), f.env_id);
      EXPECT_EQ(t.max_steps, Spec(*t.task).max_steps);
      ExpectStepsMatch(t, RunTrace(t));
      states += t.steps.size();
      for (const TraceStep& s : t.steps) carried += s.carrying.has_value();
      lava_ends += t.steps.back().terminated && t.steps.back().reward == 0.0;
    }
  }
  EXPECT_EQ(states, 4224u);  // the count FORMAT_MORE.md's issue states
  EXPECT_GT(carried, 0u);    // the key really gets carried somewhere
  EXPECT_GT(lava_ends, 0u);  // and lava really ends episodes
}

// The facade (Step with auto-reset) gives the same states, then the terminal obs and a fresh generated episode.
TEST(GoldenMore, BatchedEnvMatchesTracesWithAutoReset) {
  for (const TaskFile& f : kFiles) {
    for (const Trace& t : ReadGoldenTraces(PathOf(f.env_id))) {
      SCOPED_TRACE(t.id + " " + f.env_id);
      ExpectFacadeReplays(t);
    }
  }
}

// Emitting the parsed traces with the engine's steps gives the files back byte for byte.
TEST(GoldenMore, FormatTraceReproducesFilesByteForByte) {
  for (const TaskFile& f : kFiles) {
    std::ifstream in(PathOf(f.env_id));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      Trace t = ParseTraceLine(line, ++n);
      t.steps = RunTrace(t);
      ASSERT_EQ(FormatTrace(t), line) << f.env_id << " line " << n;
    }
    EXPECT_EQ(static_cast<size_t>(n), f.traces);
  }
}

TEST(GoldenMore, BadTaskHeadersNameTheField) {
  std::ifstream in(PathOf("MiniGrid-DoorKey-8x8-v0"));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  auto error_of = [](std::string text) {
    try {
      ParseTraceLine(text, 4);
    } catch (const TraceError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = line;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  EXPECT_EQ(error_of(replaced("MiniGrid-DoorKey-8x8-v0", "MiniGrid-DoorKey-7x7-v0")),
            "line 4: env_id = \"MiniGrid-DoorKey-7x7-v0\" is not a Minigrid task the engine knows");
  EXPECT_EQ(error_of(replaced("MiniGrid-DoorKey-8x8-v0", "MiniGrid-DoorKey-5x5-v0")),
            "line 4: width = 8 but MiniGrid-DoorKey-5x5-v0 is 5x5");
  EXPECT_EQ(error_of(replaced("\"width\":8", "\"width\":9")),
            "line 4: width = 9 but MiniGrid-DoorKey-8x8-v0 is 8x8");
  EXPECT_EQ(error_of(replaced("\"grid\":[2,5,0", "\"grid\":[3,2,0")),
            "line 4: grid cell (0, 0) = [3, 2, 0] is not an object the engine models");  // a floor tile
  EXPECT_EQ(error_of(replaced("\"grid\":[2,5,0", "\"grid\":[2,1,0")),
            "line 4: grid cell (0, 0) = [2, 1, 0] is not an object the engine models");  // a green wall
  EXPECT_EQ(error_of(replaced("\"agent_start_dir\":3", "\"agent_start_dir\":4")),
            "line 4: agent_start_dir = 4 is outside 0..3");
}

}  // namespace
}  // namespace gridppo::engine
