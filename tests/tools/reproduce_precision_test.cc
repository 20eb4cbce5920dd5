// `gridppo reproduce --precision auto|float32|bf16` -> the nn.precision of every run's config, and the table's first
// line and results.json saying which ran. auto is the precision nn::FasterPrecision picks for this CPU.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "nn/precision.h"

namespace {

namespace fs = std::filesystem;
using gridppo::testing_cli::Result;
using gridppo::testing_cli::RunCli;
using gridppo::testing_cli::Slurp;

// One tiny phase 1 run; returns the precision its config, the table and results.json name (they must agree).
std::string RanPrecision(const std::string& flags) {
  const std::string out = gridppo::test::TempPath("precision");
  fs::remove_all(out);
  const Result r = RunCli("reproduce --phases phase1 --seeds 1 --episodes 5 --set ppo.n_steps=64 --set ppo.batch_size=32 "
                          "--set run.total_timesteps=128 --quiet --out '" + out + "' " + flags);
  EXPECT_EQ(r.code, 0) << r.err;
  const std::string toml = Slurp(out + "/phase1/seed1/config.toml");
  const std::string table = Slurp(out + "/results.md");
  const std::string json = nlohmann::json::parse(Slurp(out + "/results.json"))["precision"].get<std::string>();
  fs::remove_all(out);
  const bool toml_bf16 = toml.find("precision = \"bf16\"") != std::string::npos;
  EXPECT_EQ(toml_bf16, json == "bf16") << toml;
  EXPECT_NE(table.find(json == "bf16" ? "eval episodes, bf16 products, float32 sums)" : "eval episodes, float32)"),
            std::string::npos)
      << table;
  return json;
}

TEST(ReproducePrecision, AutoIsTheFasterPrecisionOfThisCpu) {
  EXPECT_EQ(RanPrecision(""), gridppo::nn::ToString(gridppo::nn::FasterPrecision()));
  EXPECT_EQ(RanPrecision("--precision float32"), "float32");
  // A --set comes after the flag and wins, as everywhere else.
  EXPECT_EQ(RanPrecision("--precision auto --set nn.precision=float32"), "float32");
}

TEST(ReproducePrecision, AnUnknownPrecisionOrBf16WithoutTheCpuFeatureIsRefused) {
  const std::string out = gridppo::test::TempPath("precision_bad");
  fs::remove_all(out);
  Result r = RunCli("reproduce --precision fp16 --seeds 1 --quiet --out '" + out + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--precision must be one of auto, float32, bf16 (got \"fp16\")"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out + "/phase1"));
  if (!gridppo::nn::CpuHasBf16()) {
    r = RunCli("reproduce --precision bf16 --seeds 1 --quiet --out '" + out + "'");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("AVX512_BF16"), std::string::npos) << r.err;
  }
  fs::remove_all(out);
}

}  // namespace
