// ProgressToKeep: what a resume keeps of progress.csv (header + rows 1..U), and the exact refusals.
#include "ppo/progress_csv.h"

#include <gtest/gtest.h>

namespace gridppo::ppo {
namespace {

const std::vector<std::string> kColumns = {"train/loss", "time/iterations", "rollout/ep_rew_mean"};
const std::string kHeader = "train/loss,time/iterations,rollout/ep_rew_mean\n";

std::string Refusal(const std::string& text, int64_t update) {
  try {
    ProgressToKeep(text, kColumns, update, "p.csv");
  } catch (const ProgressCsvError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ProgressCsvTest, KeepsTheHeaderAndTheRowsUpToTheCheckpoint) {
  const std::string rows = "0.5,1,\n0.25,2,nan\n-1e-3,3,0.5\n";
  EXPECT_EQ(ProgressToKeep(kHeader + rows + "x,4,garbage\n0.1,", kColumns, 2, "p.csv"),
            kHeader + "0.5,1,\n0.25,2,nan\n");
  EXPECT_EQ(ProgressToKeep(kHeader + rows, kColumns, 3, "p.csv"), kHeader + rows);
  EXPECT_EQ(ProgressToKeep(kHeader + rows, kColumns, 0, "p.csv"), kHeader);
  // Empty, or a header a kill cut short: the logger starts the file again.
  EXPECT_EQ(ProgressToKeep("", kColumns, 3, "p.csv"), "");
  EXPECT_EQ(ProgressToKeep("train/lo", kColumns, 3, "p.csv"), "");
}

TEST(ProgressCsvTest, RefusesWhatIsWrongBeforeTheCheckpointNamingTheLine) {
  const std::string tail = "; a resume appends only to this run's own rows in order (restore the file, or move it "
                           "aside to resume with a new one)";
  EXPECT_EQ(Refusal("train/loss,time/iterations\n0.5,1\n", 1),
            "p.csv line 1: the header is not this run's: column 3 is '(none)', expected 'rollout/ep_rew_mean'" + tail);
  EXPECT_EQ(Refusal(kHeader + "0.5,2,\n0.5,1,\n", 2),
            "p.csv line 2: time/iterations is '2', expected 1 (rows out of order or missing)" + tail);
  EXPECT_EQ(Refusal(kHeader + "0.5,1,\n0.5,2\n", 2), "p.csv line 3: the row has 2 cells, expected 3 ('0.5,2')" + tail);
  EXPECT_EQ(Refusal(kHeader + "0.5,1, 7\n", 1), "p.csv line 2: rollout/ep_rew_mean is ' 7', not a number" + tail);
  EXPECT_EQ(Refusal(kHeader + "0.5,1.0,\n", 1),
            "p.csv line 2: time/iterations is '1.0', expected 1 (rows out of order or missing)" + tail);
  EXPECT_EQ(Refusal(kHeader + "0.5,1,\n0.5,2,", 2),
            "p.csv line 3: the file ends after the row of update 1, but the checkpoint is at update 2" + tail);
}

}  // namespace
}  // namespace gridppo::ppo
