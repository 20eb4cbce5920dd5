// `gridppo reproduce --task T`: the study's phases on another Minigrid task -> each run's config (the phase's
// hyperparameters, the task's own env settings) and a table that names the task and has no published column.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "cli_runner.h"

namespace {

namespace fs = std::filesystem;
using gridppo::testing_cli::Result;
using gridppo::testing_cli::RunCli;
using gridppo::testing_cli::Slurp;

TEST(ReproduceTask, RunsThePhasesOnTheTaskWithItsOwnStepLimit) {
  const std::string out = gridppo::test::TempPath("empty");
  fs::remove_all(out);
  const Result r = RunCli(
      "reproduce --task MiniGrid-Empty-8x8-v0 --phases phase1,phase2 --seeds 1 --episodes 10 --set ppo.n_steps=32 "
      "--set ppo.batch_size=32 --set run.total_timesteps=256 --quiet --out '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* phase : {"phase1", "phase2"}) {
    const std::string toml = Slurp(out + "/" + phase + "/seed1/config.toml");
    EXPECT_NE(toml.find("task = \"MiniGrid-Empty-8x8-v0\""), std::string::npos) << phase << ":\n" << toml;
    EXPECT_NE(toml.find("\nmax_steps = 0\n"), std::string::npos) << phase << ": the phases' 400 must give way";
  }
  const std::string table = Slurp(out + "/results.md");
  EXPECT_NE(table.find("gridppo reproduce on MiniGrid-Empty-8x8-v0: 2 runs"), std::string::npos) << table;
  EXPECT_NE(table.find("| phase1 |"), std::string::npos) << table;
  EXPECT_EQ(table.find(" s / "), std::string::npos) << "RobotToExit's published figures beside another task:\n"
                                                     << table;
  fs::remove_all(out);
}

TEST(ReproduceTask, AnUnknownOrEmptyTaskIsRefusedBeforeAnythingTrains) {
  const std::string out = gridppo::test::TempPath("bad");
  fs::remove_all(out);
  Result r = RunCli("reproduce --task MiniGrid-Empty-9x9-v0 --seeds 1 --quiet --out '" + out + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("env.task"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("MiniGrid-Empty-9x9-v0"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out + "/phase1"));
  r = RunCli("reproduce --task '' --seeds 1 --quiet --out '" + out + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--task must name a task"), std::string::npos) << r.err;
  fs::remove_all(out);
}

}  // namespace
