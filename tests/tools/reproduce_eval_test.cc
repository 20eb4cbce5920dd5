// A sweep takes a run's result only from the run's own final evaluation (eval.json's provenance): an `eval` of the
// run with other settings in between makes the next `reproduce` evaluate again, never report that eval's figures.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "cli_runner.h"

namespace {

namespace fs = std::filesystem;
using gridppo::testing_cli::Result;
using gridppo::testing_cli::RunCli;
using gridppo::testing_cli::Slurp;

TEST(ReproduceEval, AnotherProtocolsEvalJsonIsNotTheRunsResult) {
  const std::string out = gridppo::test::TempPath("reproduce_eval");
  fs::remove_all(out);
  const std::string sweep = "reproduce --phases phase1 --seeds 1 --episodes 10 --set ppo.n_steps=32 "
                            "--set ppo.batch_size=32 --set run.total_timesteps=256 --no-long --quiet --out '" +
                            out + "'";
  Result r = RunCli(sweep);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string run = out + "/phase1/seed1";
  nlohmann::json own = nlohmann::json::parse(Slurp(run + "/eval.json"));
  EXPECT_EQ(own["provenance"]["written_by"], "train");
  EXPECT_EQ(own["episodes"], 10);

  r = RunCli("eval '" + run + "' --episodes 1 --stochastic --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json other = nlohmann::json::parse(Slurp(run + "/eval.json"));
  EXPECT_EQ(other["provenance"]["written_by"], "eval");
  EXPECT_EQ(other["episodes"], 1);

  r = RunCli(sweep);
  ASSERT_EQ(r.code, 0) << r.err;
  own = nlohmann::json::parse(Slurp(run + "/eval.json"));
  EXPECT_EQ(own["provenance"]["written_by"], "train");
  EXPECT_EQ(own["episodes"], 10);
  EXPECT_EQ(own["deterministic"], true);
  fs::remove_all(out);
}

}  // namespace
