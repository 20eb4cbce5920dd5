// Reliability: a diverging run stops at its first non-finite update, naming it (the CLI end to end).
#include "reliability_support.h"

namespace gridppo::reliability_test {
namespace {

// ---------------------------------------------------------------------------------------------------------------
// Numerical guards (the poisoned-weight and rollback cases run in-process through the trainer's test seam:
// tests/ppo/trainer_test.cc).

TEST(ReliabilityNonFiniteTest, TrulyDivergingLearningRateStopsAtTheFirstUpdate) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::vector<std::string> args = SmallRun(run);
  args.insert(args.end(), {"--set", "ppo.lr=1e20"});
  std::string err;
  EXPECT_EQ(RunCli(args, tmp / "div", &err), 2);
  EXPECT_EQ(err.rfind("gridppo: error: update 1: train/loss is ", 0), 0u) << err;
  EXPECT_NE(err.find("nan (non-finite); training stopped and no checkpoint had been written yet\n"), std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(Latest(run)));
}


}  // namespace
}  // namespace gridppo::reliability_test
