// Reliability: SIGINT/SIGTERM stop `gridppo train` after an update with a checkpoint and a resume hint.
#include "reliability_support.h"

namespace gridppo::reliability_test {
namespace {

// ---------------------------------------------------------------------------------------------------------------
// Signals.

TEST(ReliabilitySignalTest, SigintThenSigtermStopAfterAnUpdateWithACheckpointAndAResumeHint) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  // Periodic checkpoints are far apart, so the latest checkpoint can only come from the stop itself.
  std::vector<std::string> args = SmallRun(run, 1'000'000);
  args.insert(args.end(), {"--set", "run.checkpoint_every=100000"});
  {
    Child c(args, tmp / "first");
    ASSERT_TRUE(WaitForRows(run, 2, c)) << c.err();
    c.Signal(SIGINT);
    EXPECT_EQ(c.Wait(), 130);
    EXPECT_FALSE(c.KilledBySignal());
    EXPECT_NE(c.err().find("Resume with: gridppo train --resume " + run.string() + "\n"), std::string::npos) << c.err();
    bool finite = false;
    const int64_t update = LoadedUpdate(Latest(run), &finite);
    EXPECT_TRUE(finite);
    EXPECT_GE(update, 2);
    // The logs were flushed: one row per update up to the checkpoint, and none after it.
    EXPECT_EQ(ProgressIterations(run), OneTo(update));
    ExpectEvalLoads(run, tmp);
  }
  const int64_t first_stop = LoadedUpdate(Latest(run));
  {
    Child c({"train", "--resume", run.string(), "--quiet"}, tmp / "second");
    ASSERT_TRUE(WaitForRows(run, first_stop + 2, c)) << c.err();
    c.Signal(SIGTERM);
    EXPECT_EQ(c.Wait(), 143);
    EXPECT_FALSE(c.KilledBySignal());
    EXPECT_NE(c.err().find("stopped by signal 15"), std::string::npos) << c.err();
    EXPECT_NE(c.err().find("Resume with: gridppo train --resume " + run.string()), std::string::npos) << c.err();
    const int64_t update = LoadedUpdate(Latest(run));
    EXPECT_GE(update, first_stop + 2);
    EXPECT_EQ(ProgressIterations(run), OneTo(update));
    ExpectEvalLoads(run, tmp);
  }
}

TEST(ReliabilitySignalTest, SecondSigintExitsAtOnceAndKeepsTheCheckpoint) {
  // The first SIGINT may land between an update's checkpoint and the run's stop check, so the run stops at that
  // boundary before the second one is sent (seen once in a CI run). Then the scenario did not happen, and a fresh
  // run tries again; a run that is still going gets the second SIGINT and must exit at once.
  for (int attempt = 1; attempt <= 5; ++attempt) {
    TempDir tmp;
    const fs::path run = tmp / "run";
    // Long updates (16384 steps each) so that the second SIGINT arrives mid-update.
    std::vector<std::string> args = SmallRun(run, 10'000'000);
    args.insert(args.end(), {"--set", "ppo.n_steps=16384", "--set", "ppo.batch_size=4096"});
    Child c(args, tmp / "child");
    ASSERT_TRUE(WaitForRows(run, 1, c)) << c.err();
    // Wait for the first update's checkpoint to be in place.
    while (!fs::exists(Latest(run)) && !c.Exited()) std::this_thread::sleep_for(5ms);
    c.Signal(SIGINT);
    std::this_thread::sleep_for(50ms);  // two signals sent back to back could merge into one
    if (c.Exited()) {
      EXPECT_EQ(c.Wait(), 130) << c.err();
      continue;  // stopped at an update boundary by the first signal: try again
    }
    const auto t = std::chrono::steady_clock::now();
    c.Signal(SIGINT);
    EXPECT_EQ(c.Wait(), 130);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    // A run that had already reached its stop check when the second signal came exits the ordinary way.
    if (c.err().find("second interrupt, exiting now") == std::string::npos) {
      EXPECT_NE(c.err().find("stopped by signal 2"), std::string::npos) << c.err();
      continue;
    }
    EXPECT_LT(seconds, 1.0);
    // Whatever instant the exit came at, latest.safetensors is one whole checkpoint: the old one or a new one.
    bool finite = false;
    EXPECT_GE(LoadedUpdate(Latest(run), &finite), 1);
    EXPECT_TRUE(finite);
    ExpectEvalLoads(run, tmp);
    return;
  }
  FAIL() << "in 5 runs the first SIGINT always stopped the run before the second one could be tested";
}

bool ExitsWithin(Child& c, std::chrono::seconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (!c.Exited() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(20ms);
  return c.Exited();
}

// A signal during the final evaluation (2M episodes would take hours) ends it within a step: every checkpoint is
// already on disk, eval.json is not written, and the exit code is the signal's.
TEST(ReliabilitySignalTest, SigintDuringTheFinalEvaluationStopsItAfterTheCheckpoints) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::vector<std::string> args = SmallRun(run, 512);  // 2 updates
  args.insert(args.end(), {"--set", "run.eval_episodes=2000000"});
  Child c(args, tmp / "child");
  ASSERT_TRUE(WaitForRows(run, 2, c)) << c.err();
  // The final checkpoint is written before the final evaluation starts.
  while (LoadedUpdateOr(Latest(run), -1) != 2 && !c.Exited()) std::this_thread::sleep_for(20ms);
  std::this_thread::sleep_for(300ms);
  c.Signal(SIGINT);
  ASSERT_TRUE(ExitsWithin(c, 30s)) << "still running 30 s after the signal";
  EXPECT_EQ(c.Wait(), 130) << c.err();
  EXPECT_NE(c.err().find("Resume with: gridppo train --resume " + run.string()), std::string::npos) << c.err();
  EXPECT_EQ(LoadedUpdate(Latest(run)), 2);
  EXPECT_FALSE(fs::exists(run / "eval.json"));
}

// A signal during the quick evaluation that picks the best checkpoint (500 episodes of up to 10M steps each): the
// update's checkpoints are written first, the interrupted pick is left for the resume, and the exit is the signal's.
TEST(ReliabilitySignalTest, SigtermDuringTheQuickEvaluationWritesTheCheckpointFirst) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::vector<std::string> args = SmallRun(run, 1'000'000);
  args.insert(args.end(), {"--set", "env.max_steps=10000000"});
  Child c(args, tmp / "child");
  ASSERT_TRUE(WaitForRows(run, 1, c)) << c.err();
  c.Signal(SIGTERM);
  ASSERT_TRUE(ExitsWithin(c, 30s)) << "still running 30 s after the signal";
  EXPECT_EQ(c.Wait(), 143) << c.err();
  EXPECT_EQ(LoadedUpdate(Latest(run)), 1);
  EXPECT_EQ(Slurp(run / "checkpoints" / "best_pending.txt"), "1\n");
  EXPECT_FALSE(fs::exists(run / "checkpoints" / "best.safetensors"));
  EXPECT_EQ(ProgressIterations(run), OneTo(1));
}


}  // namespace
}  // namespace gridppo::reliability_test
