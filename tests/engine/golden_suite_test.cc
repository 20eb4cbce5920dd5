// Golden parity of the whole MiniGrid suite: every trace in golden_suite/ (the 70 ids beyond golden_more's five) ->
// RunTrace -> every field of every step (obs, pose, reward, flags, carrying, a carried box's content and
// Dynamic-Obstacles' balls) against what real Minigrid 2.3.1 recorded; the auto-reset facade on the same actions;
// and FormatTrace writing each line back byte for byte.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "engine/batched_env.h"
#include "engine/cell.h"
#include "engine/trace.h"
#include "golden_traces.h"

namespace gridppo::engine {
namespace {

namespace fs = std::filesystem;

std::string SuiteDir() { return std::string(GRIDPPO_SHARED_DIR) + "/golden_suite"; }

// Every public trace file, by env id.
std::map<std::string, std::string> SuiteFiles() {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::directory_iterator(SuiteDir())) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = "_public.jsonl.gz";
    if (name.size() > suffix.size() && name.ends_with(suffix)) {
      files[name.substr(0, name.size() - suffix.size())] = entry.path().string();
    }
  }
  return files;
}

TEST(GoldenSuite, EveryIdHasATraceFileAndATask) {
  const auto files = SuiteFiles();
  EXPECT_EQ(files.size(), 70u);  // FORMAT_SUITE.md: 75 ids, golden_more's five recorded there
  int tasks = 0;
  for (int i = 1; i < kNumTasks; ++i) {
    const std::string name(kTaskSpecs[i].name);
    const bool in_more = static_cast<Task>(i) <= Task::kDoorKey8;
    EXPECT_EQ(files.count(name), in_more ? 0u : 1u) << name;
    tasks += !in_more;
  }
  EXPECT_EQ(tasks, 70);
}

TEST(GoldenSuite, EveryTraceMatchesEveryField) {
  size_t traces = 0, states = 0, boxes_carried = 0, obstacle_steps = 0;
  for (const auto& [id, path] : SuiteFiles()) {
    SCOPED_TRACE(id);
    for (const Trace& t : ReadGoldenTraces(path)) {
      ASSERT_TRUE(t.task.has_value());
      EXPECT_EQ(TaskName(*t.task), id);
      EXPECT_EQ(t.max_steps, Spec(*t.task).max_steps);
      ExpectStepsMatch(t, RunTrace(t));
      ++traces;
      states += t.steps.size();
      for (const TraceStep& s : t.steps) boxes_carried += s.carries_box, obstacle_steps += !s.obstacles.empty();
    }
  }
  EXPECT_EQ(traces, 1029u);   // FORMAT_SUITE.md's totals
  EXPECT_EQ(states, 72615u);
  EXPECT_GT(boxes_carried, 0u);
  EXPECT_GT(obstacle_steps, 0u);
}

// The facade (Step with auto-reset) on the same actions gives the same states, then the terminal obs and the next
// episode. Dynamic-Obstacles draws its own moves there, so its traces are only replayed by RunTrace above.
TEST(GoldenSuite, BatchedEnvMatchesTracesWithAutoReset) {
  for (const auto& [id, path] : SuiteFiles()) {
    for (const Trace& t : ReadGoldenTraces(path)) {
      if (FamilyOf(*t.task) == Family::kDynamicObstacles) continue;
      SCOPED_TRACE(t.id + " " + id);
      ExpectFacadeReplays(t);
    }
  }
}

// Emitting the parsed traces with the engine's steps gives the files back byte for byte.
TEST(GoldenSuite, FormatTraceReproducesFilesByteForByte) {
  size_t lines = 0;
  for (const auto& [id, path] : SuiteFiles()) {
    std::istringstream in(ReadGoldenText(path));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      Trace t = ParseTraceLine(line, ++n);
      t.steps = RunTrace(t);
      ASSERT_EQ(FormatTrace(t), line) << id << " line " << n;
      ++lines;
    }
  }
  EXPECT_EQ(lines, 1029u);
}

}  // namespace
}  // namespace gridppo::engine
