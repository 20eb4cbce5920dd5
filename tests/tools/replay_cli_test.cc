// CLI tests: run the built `gridppo` (path from GRIDPPO_CLI) on the golden traces and on bad input; check stdout,
// stderr and the exit code.
#include <gtest/gtest.h>

#include "cli_runner.h"
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {
using gridppo::testing_cli::Result;
using gridppo::testing_cli::RunCli;
using gridppo::testing_cli::Slurp;

std::string Golden(const char* name) { return std::string(GRIDPPO_SHARED_DIR) + "/golden/" + name; }

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// Field by field (parsed JSON), so a formatting change would not hide or fake a mismatch.
void ExpectSameTraces(const std::string& got, const std::string& want) {
  std::istringstream g(got), w(want);
  std::string gl, wl;
  int line = 0;
  while (std::getline(w, wl)) {
    ++line;
    ASSERT_TRUE(std::getline(g, gl)) << "output ends before line " << line;
    const auto gj = nlohmann::json::parse(gl), wj = nlohmann::json::parse(wl);
    for (const char* key : {"id", "kind", "walls", "actions", "seeds"}) EXPECT_EQ(gj[key], wj[key]) << line << key;
    EXPECT_EQ(gj.value("see_through_walls", true), wj.value("see_through_walls", true)) << line;
    ASSERT_EQ(gj["steps"].size(), wj["steps"].size()) << line;
    for (size_t k = 0; k < wj["steps"].size(); ++k) {
      const auto& gs = gj["steps"][k];
      const auto& ws = wj["steps"][k];
      EXPECT_EQ(gs["obs"], ws["obs"]) << line << " step " << k;
      EXPECT_EQ(gs["agent_pos"], ws["agent_pos"]) << line << " step " << k;
      EXPECT_EQ(gs["agent_dir"], ws["agent_dir"]) << line << " step " << k;
      EXPECT_NEAR(gs["reward"].get<double>(), ws["reward"].get<double>(), 1e-9) << line << " step " << k;
      EXPECT_EQ(gs["terminated"], ws["terminated"]) << line << " step " << k;
      EXPECT_EQ(gs["truncated"], ws["truncated"]) << line << " step " << k;
    }
  }
  EXPECT_FALSE(std::getline(g, gl)) << "extra output lines";
  EXPECT_GT(line, 0);
}

TEST(ReplayCli, ReproducesPublicTraces) {
  const Result r = RunCli("replay '" + Golden("public.jsonl") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  ExpectSameTraces(r.out, Slurp(Golden("public.jsonl")));
}

TEST(ReplayCli, ReproducesOccludedTraces) {
  const Result r = RunCli("replay '" + Golden("occluded_public.jsonl") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  ExpectSameTraces(r.out, Slurp(Golden("occluded_public.jsonl")));
}

TEST(ReplayCli, WallsAndActionsAloneAreEnough) {
  const std::string path = WriteTemp("replay_min.jsonl", R"({"id":"m","walls":[[2,1]],"actions":[2,1,2]})" "\n");
  const Result r = RunCli("replay '" + path + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["steps"].size(), 4u);
  EXPECT_EQ(j["steps"][1]["agent_pos"], nlohmann::json::array({1, 1}));  // blocked by the wall at (2,1)
  EXPECT_EQ(j["steps"][3]["agent_pos"], nlohmann::json::array({1, 2}));
}

TEST(ReplayCli, BadInputExitsTwoWithLineAndField) {
  const std::string good = R"({"id":"g","walls":[],"actions":[0]})";
  struct Case {
    std::string text, message;
  };
  const Case cases[] = {
      {good + "\n" + good + "\n" + R"({"id":"x","walls":[[1,2],[3,3],[9,4]],"actions":[]})",
       "gridppo: error: line 3: walls[2] = [9, 4] is outside 1..8\n"},
      {R"({"id":"x","walls":[[1,1]],"actions":[]})", "gridppo: error: line 1: walls[0] = [1, 1] is on the start\n"},
      {R"({"id":"x","walls":[[8,8]],"actions":[]})", "gridppo: error: line 1: walls[0] = [8, 8] is on the goal\n"},
      {good + "\n" + R"({"id":"x","walls":[],"actions":[0,7]})",
       "gridppo: error: line 2: actions[1] = 7 is outside 0..6\n"},
  };
  for (const Case& c : cases) {
    const Result r = RunCli("replay '" + WriteTemp("replay_bad.jsonl", c.text + "\n") + "'");
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(r.err, c.message);
    EXPECT_EQ(r.out, "");  // nothing is printed before the whole file is checked
  }
  const Result malformed = RunCli("replay '" + WriteTemp("replay_bad.jsonl", good + "\n{\"id\": \n") + "'");
  EXPECT_EQ(malformed.code, 2);
  EXPECT_EQ(malformed.err.rfind("gridppo: error: line 2: malformed JSON: ", 0), 0u) << malformed.err;
  const Result missing = RunCli("replay no/such/file.jsonl");
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(missing.err, "gridppo: error: cannot read trace file 'no/such/file.jsonl' (No such file or directory)\n");
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(RunCli("").code, 2);
  EXPECT_EQ(RunCli("replay").code, 2);
  EXPECT_EQ(RunCli("bench").code, 2);
  EXPECT_EQ(RunCli("bench env --threads 100000 --seconds 0.01").err,
            "gridppo: error: --threads: must be an integer in [0, 1024] (got 100000)\n");
  EXPECT_EQ(RunCli("render --seed 1 --wall-prob 1.5 --out x.png").err,
            "gridppo: error: --wall-prob: must be a finite number in [0, 1] (got 1.5)\n");
  const Result help = RunCli("replay --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("Example:"), std::string::npos);
}

TEST(Cli, RenderWritesAPng) {
  const std::string path = testing::TempDir() + "cli_render.png";
  const Result r = RunCli("render --seed 3 --env-index 2 --out '" + path + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Slurp(path).substr(1, 3), "PNG");
  std::remove(path.c_str());
}

TEST(Cli, BenchEnvPrintsAJsonLine) {
  const Result r = RunCli("bench env --envs 64 --threads 1 --seconds 0.02 --repeats 3");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = gridppo::testing_cli::LastJsonLine(r.out);
  EXPECT_GT(j["steps_per_s"].get<double>(), 0);
  EXPECT_NEAR(j["ns_per_step"].get<double>(), 1e9 / j["steps_per_s"].get<double>(), 1e-6);
  EXPECT_EQ(j["envs"], 64);
  EXPECT_EQ(j["threads"], 1);
  // The host probe before and after the timed repeats, printed beside them (tools/host_scaling.h).
  for (const char* when : {"before", "after"}) {
    for (const char* key : {"fma_per_s_1_thread", "fma_per_s_2_threads", "two_thread_scaling",
                            "read_bytes_per_s_1_thread", "read_bytes_per_s_2_threads"}) {
      EXPECT_GT(j["host"][when][key].get<double>(), 0) << when << " " << key;
    }
  }
  EXPECT_NE(r.out.find("host before / after: FMA-only loop 1 thread "), std::string::npos) << r.out;
  // The resident set with the env alive, which the probe's freed buffers do not inflate as they do the peak.
  EXPECT_GT(j["rss_kib"].get<long>(), 0);
  EXPECT_LE(j["rss_kib"].get<long>(), j["peak_rss_kib"].get<long>());
}

}  // namespace
