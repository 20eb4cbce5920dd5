// `gridppo ablate --groups`: every documented combination of groups runs, each variant's runs in a directory of
// its own group (theory-on and literal-on both have a "phase1" and a "phase1 + multi-batch", of K = 2 and K = 4),
// and the table has a row per group and variant.
#include <algorithm>
#include <string>

#include "reliability_support.h"

namespace gridppo::reliability_test {
namespace {

TEST(AblateGroupsTest, TheoryOnAndLiteralOnRunSideBySide) {
  TempDir tmp;
  const fs::path out = tmp / "abl";
  std::string err;
  // One update per run and one evaluation episode: the test is about the directories, not the results.
  const int code = RunCli({"ablate", "--groups", "theory-on,literal-on", "--seeds", "1", "--episodes", "1", "--set",
                           "run.total_timesteps=1", "--quiet", "--out", out.string()},
                          tmp / "ablate", &err);
  ASSERT_EQ(code, 0) << err;
  for (const char* group : {"theory-on", "literal-on"}) {
    for (const char* variant : {"phase1", "phase1___multi_batch"}) {
      EXPECT_TRUE(fs::exists(out / group / variant / "seed1" / "eval.json")) << group << "/" << variant;
    }
  }
  const std::string csv = Slurp(out / "ablation.csv");
  EXPECT_NE(csv.find("\ntheory-on,phase1 + multi-batch,1,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nliteral-on,phase1 + multi-batch,1,"), std::string::npos) << csv;
  // The markdown table has no group column: a shared name carries its group, a name of one group does not.
  const std::string md = Slurp(out / "ablation.md");
  EXPECT_NE(md.find("\n| phase1 (theory-on) |"), std::string::npos) << md;
  EXPECT_NE(md.find("\n| phase1 + multi-batch (literal-on) |"), std::string::npos) << md;
  EXPECT_NE(md.find("\n| phase2 |"), std::string::npos) << md;
  // theory-on: phase1 and phase2, each bare, with 3 elements and with all; literal-on: phase1 bare and with 4.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 10 + 5) << csv;
}

}  // namespace
}  // namespace gridppo::reliability_test
