// The library's run loop, in-process: a NaN poisoned through the test seam stops the run naming the update and the
// quantity and keeps the last good checkpoint; rollback reloads it at half the learning rate; the cap stops it.
#include "ppo/trainer.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "ppo/checkpoint.h"

namespace gridppo::ppo {
namespace {
namespace fs = std::filesystem;

struct TempRun {
  TempRun() {
    std::string t = testing::TempDir() + "gridppo-trainer-XXXXXX";
    if (::mkdtemp(t.data()) == nullptr) ADD_FAILURE() << "mkdtemp failed";
    root = t;
  }
  ~TempRun() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
  fs::path root;
  fs::path run() const { return root / "run"; }
  fs::path latest() const { return run() / "checkpoints" / "latest.safetensors"; }
};

Config SmallPhase1() {
  return LoadConfig("phase1", std::nullopt,
                    {"ppo.n_steps=256", "run.total_timesteps=8192", "run.checkpoint_every=1", "run.eval_episodes=50"});
}

// The seam: poison the first policy parameter right after update `at` (once).
SessionOptions PoisonAfter(const TempRun& t, int64_t at) {
  SessionOptions o;
  o.out_dir = t.run().string();
  o.after_update_for_test = [at, done = false](Learner& l) mutable {
    if (!done && l.update() == at) l.net().params()[0] = std::numeric_limits<float>::quiet_NaN(), done = true;
  };
  return o;
}

int64_t LoadedUpdate(const fs::path& checkpoint, bool* finite) {
  Learner learner(CheckpointConfig(checkpoint.string()));
  LoadCheckpoint(checkpoint.string(), learner);
  *finite = true;
  for (float p : learner.net().params()) *finite = *finite && std::isfinite(p);
  return learner.update();
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

template <typename F>
std::string NonFiniteMessage(F&& f) {
  try {
    f();
  } catch (const NonFiniteError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(TrainerTest, PoisonedWeightStopsNamingUpdateAndQuantityAndKeepsTheLastCheckpoint) {
  TempRun t;
  const SessionOptions o = PoisonAfter(t, 5);
  EXPECT_EQ(NonFiniteMessage([&] { RunTrainingSession(SmallPhase1(), o); }),
            "update 5: policy parameter #0 is nan (non-finite); training stopped and the last good checkpoint " +
                t.latest().string() + " was kept");
  bool finite = false;
  EXPECT_EQ(LoadedUpdate(t.latest(), &finite), 4);
  EXPECT_TRUE(finite);
  EXPECT_FALSE(fs::exists(t.run() / "checkpoints" / "update_000005.safetensors"));
  bool best_finite = false;
  (void)LoadedUpdate(t.run() / "checkpoints" / "best.safetensors", &best_finite);
  EXPECT_TRUE(best_finite);
}

TEST(TrainerTest, RollbackReloadsTheLastCheckpointAtHalfTheLearningRate) {
  TempRun t;
  SessionOptions o = PoisonAfter(t, 5);
  o.on_nonfinite = NonFinitePolicy::kRollback;
  std::vector<std::string> notices;
  o.on_rollback = [&](const std::string& line) { notices.push_back(line); };
  std::vector<double> lrs;
  o.on_update = [&](const Learner& l) { lrs.push_back(l.diagnostics().at("train/learning_rate")); };
  const SessionResult r = RunTrainingSession(SmallPhase1(), o);
  EXPECT_FALSE(r.stopped);
  const std::string line =
      "update 5: policy parameter #0 is nan; rolled back to the checkpoint of update 4, ppo.lr 1e-4 -> 5e-5";
  EXPECT_EQ(Slurp(t.run() / "rollbacks.log"), line + "\n");
  EXPECT_EQ(notices, std::vector<std::string>{line});
  EXPECT_EQ(CheckpointConfig(t.latest().string()).ppo.lr, 5e-5);
  EXPECT_NE(Slurp(t.run() / "config.toml").find("\nlr = 5e-5\n"), std::string::npos);
  bool finite = false;
  EXPECT_EQ(LoadedUpdate(t.latest(), &finite), 32);
  // Updates 1-4 at 1e-4, the poisoned update 5 is not reported, then 5..32 again at 5e-5.
  ASSERT_EQ(lrs.size(), 4u + 28u);
  for (size_t i = 0; i < lrs.size(); ++i) EXPECT_EQ(lrs[i], i < 4 ? 1e-4 : 5e-5) << i;
}

TEST(TrainerTest, RollbackCapStopsTheRun) {
  TempRun t;
  SessionOptions o = PoisonAfter(t, 3);
  o.on_nonfinite = NonFinitePolicy::kRollback;
  o.max_rollbacks = 0;
  EXPECT_EQ(NonFiniteMessage([&] { RunTrainingSession(SmallPhase1(), o); }),
            "update 3: policy parameter #0 is nan (non-finite); training stopped and the last good checkpoint " +
                t.latest().string() + " was kept (no rollback left: 0 of 0 used)");
  bool finite = false;
  EXPECT_EQ(LoadedUpdate(t.latest(), &finite), 2);
}

TEST(TrainerTest, StopRequestEndsTheRunAfterTheUpdateWithACheckpoint) {
  TempRun t;
  SessionOptions o;
  o.out_dir = t.run().string();
  int updates = 0;
  o.on_update = [&](const Learner&) { ++updates; };
  o.stop_requested = [&] { return updates >= 2; };
  const SessionResult r = RunTrainingSession(SmallPhase1(), o);
  EXPECT_TRUE(r.stopped);
  bool finite = false;
  // Polled again after on_update: a stop that on_update itself causes ends the run at that update.
  EXPECT_EQ(LoadedUpdate(t.latest(), &finite), 2);
}

// A stop inside the quick evaluation before a checkpoint: that update's checkpoints are written, the pick is left
// to the resume (best_pending.txt), and the resumed run ends with the uninterrupted run's best and latest files.
TEST(TrainerTest, StopDuringTheQuickEvaluationIsFinishedByTheResumeBitExactly) {
  const Config cfg = LoadConfig("phase1", std::nullopt,
                                {"ppo.n_steps=256", "run.total_timesteps=2048", "run.checkpoint_every=1",
                                 "run.eval_episodes=50"});
  TempRun whole, cut;
  SessionOptions o;
  o.out_dir = whole.run().string();
  o.evaluate = true;
  RunTrainingSession(cfg, o);

  o.out_dir = cut.run().string();
  int updates = 0, polls = 0;
  o.on_update = [&](const Learner&) { ++updates; };
  // After update 4: the first poll is the one before its checkpoints, the next ones are the quick evaluation's steps.
  o.stop_requested = [&] { return updates == 3 && ++polls > 5; };
  const SessionResult r = RunTrainingSession(cfg, o);
  EXPECT_TRUE(r.stopped);
  bool finite = false;
  EXPECT_EQ(LoadedUpdate(cut.latest(), &finite), 4);
  EXPECT_EQ(Slurp(cut.run() / "checkpoints" / "best_pending.txt"), "4\n");
  EXPECT_FALSE(fs::exists(cut.run() / "eval.json"));

  o.resume = true;
  o.on_update = nullptr;
  o.stop_requested = nullptr;
  EXPECT_FALSE(RunTrainingSession(cfg, o).stopped);
  EXPECT_FALSE(fs::exists(cut.run() / "checkpoints" / "best_pending.txt"));
  for (const char* f : {"best.safetensors", "latest.safetensors"}) {  // the run state: all but the wall-clock times
    EXPECT_TRUE(RunStateBytes((cut.run() / "checkpoints" / f).string()) ==
                RunStateBytes((whole.run() / "checkpoints" / f).string()))
        << f;
  }
  EXPECT_EQ(Slurp(cut.run() / "checkpoints" / "best_score.txt"), Slurp(whole.run() / "checkpoints" / "best_score.txt"));
  EXPECT_TRUE(fs::exists(cut.run() / "eval.json"));
}

// A stop inside the final evaluation keeps the final checkpoint and writes no eval.json; a resume evaluates.
TEST(TrainerTest, StopDuringTheFinalEvaluationWritesNoEvalJson) {
  const Config cfg = LoadConfig("phase1", std::nullopt,
                                {"ppo.n_steps=256", "run.total_timesteps=512", "run.eval_episodes=200"});
  TempRun t;
  SessionOptions o;
  o.out_dir = t.run().string();
  int updates = 0, polls = 0;
  o.on_update = [&](const Learner&) { ++updates; };
  o.stop_requested = [&] { return updates == 2 && ++polls > 3; };  // the poll after on_update, then eval steps
  const SessionResult r = RunTrainingSession(cfg, o);
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.clean.episodes, 0);
  bool finite = false;
  EXPECT_EQ(LoadedUpdate(t.latest(), &finite), 2);
  EXPECT_FALSE(fs::exists(t.run() / "eval.json"));
  o.resume = true;
  o.on_update = nullptr;
  o.stop_requested = nullptr;
  const SessionResult again = RunTrainingSession(cfg, o);
  EXPECT_FALSE(again.stopped);
  EXPECT_EQ(again.clean.episodes, 200);
  EXPECT_TRUE(fs::exists(t.run() / "eval.json"));
}

}  // namespace
}  // namespace gridppo::ppo
