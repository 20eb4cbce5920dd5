// `mpirun -np 2 gridppo train ...`, one data-parallel run: a repeat gives the same bits; a resume on the same ranks
// continues bit-exactly; a resume on another rank count is refused; a rank killed mid-run ends the job, and a stop
// signal to one rank stops both after the same update; either way the run resumes to the uninterrupted run's bits. Each test starts mpirun from this process (as
// root in CI, see mpi_launch.h); budgets are a few seconds of training.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <string>

#include "cli_runner.h"
#include "mpi_launch.h"
#include "ppo/checkpoint.h"

namespace {

// The CLI runner's and the mpirun helpers' names, unqualified.
using namespace gridppo::testing_cli;
using namespace gridppo::testing_mpi;

// 16 envs (8 per rank) x 64 steps = 1024 per update; a checkpoint after every update.
std::string Train(const fs::path& out, int updates, const std::string& extra = "") {
  return "train --preset phase2 --quiet --set env.n_envs=16 --set ppo.n_steps=64 --set ppo.batch_size=256 "
         "--set run.eval_episodes=20 --set run.checkpoint_every=1 --set run.total_timesteps=" +
         std::to_string(1024 * updates) + " " + extra + " --out '" + out.string() + "'";
}

fs::path Latest(const fs::path& run) { return run / "checkpoints" / "latest.safetensors"; }

std::string State(const fs::path& run) { return gridppo::ppo::RunStateBytes(Latest(run).string()); }

std::string EvalWithoutSeconds(const fs::path& run) {
  std::string s = Slurp((run / "eval.json").string());
  for (size_t at = s.find("\"seconds\":"); at != std::string::npos; at = s.find("\"seconds\":", at + 1)) {
    s.erase(at, s.find_first_of(",\n}", at) - at);
  }
  return s;
}

TEST(MpiTrainTest, TwoRanksTrainOneRunAndARepeatGivesTheSameBits) {
  TempDir tmp("dp_repeat");
  const fs::path a = tmp.path / "a", b = tmp.path / "b";
  const Result ra = RunShell(Mpirun(2) + " " + Train(a, 4), (tmp.path / "a").string());
  ASSERT_EQ(ra.code, 0) << ra.err;
  const Result rb = RunShell(Mpirun(2) + " " + Train(b, 4), (tmp.path / "b").string());
  ASSERT_EQ(rb.code, 0) << rb.err;
  EXPECT_TRUE(State(a) == State(b)) << "two runs of the same command on 2 ranks differ";
  EXPECT_EQ(EvalWithoutSeconds(a), EvalWithoutSeconds(b));
  // Rank 0 wrote the run: every update's row, and the summary names the ranks.
  EXPECT_NE(Slurp((a / "summary.md").string()).find("data-parallel: 2 ranks of 8 envs"), std::string::npos);
  EXPECT_EQ(gridppo::ppo::ReadCheckpointProgress(Latest(a).string()).timesteps, 4096);
}

TEST(MpiTrainTest, AResumeOnTheSameRanksContinuesBitExactly) {
  TempDir tmp("dp_resume");
  const fs::path whole = tmp.path / "whole", cut = tmp.path / "cut";
  const Result r = RunShell(Mpirun(2) + " " + Train(whole, 4), (tmp.path / "whole").string());
  ASSERT_EQ(r.code, 0) << r.err;
  // The same run as a kill after update 2 would leave it: update 2's checkpoint is the latest, no evaluation yet.
  fs::copy(whole, cut, fs::copy_options::recursive);
  fs::copy_file(cut / "checkpoints" / "update_000002.safetensors", Latest(cut), fs::copy_options::overwrite_existing);
  fs::remove(cut / "eval.json");
  const Result again = RunShell(Mpirun(2) + " train --quiet --resume '" + cut.string() + "'", (tmp.path / "again").string());
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_TRUE(State(cut) == State(whole)) << "the resumed run left the uninterrupted one";
  EXPECT_EQ(EvalWithoutSeconds(cut), EvalWithoutSeconds(whole));
}

TEST(MpiTrainTest, PrintConfigOnRanksIsRefusedForWhatItIs) {
  // --print-config needs no --out; the refusal was "train needs --out DIR", a rule that does not apply to it.
  TempDir tmp("dp_print");
  const Result r = RunShell(Mpirun(2) + " train --print-config", (tmp.path / "p").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("gridppo: error: --print-config runs without mpirun/srun"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("needs --out"), std::string::npos) << r.err;
}

TEST(MpiTrainTest, AResumeOnAnotherRankCountIsRefused) {
  TempDir tmp("dp_refused");
  const fs::path ranks = tmp.path / "ranks", single = tmp.path / "single";
  ASSERT_EQ(RunShell(Mpirun(2) + " " + Train(ranks, 1), (tmp.path / "r").string()).code, 0);
  ASSERT_EQ(RunCli(Train(single, 1)).code, 0);
  const std::string before = State(ranks);
  const Result one = RunCli("train --quiet --resume '" + ranks.string() + "' --set run.total_timesteps=2048");
  EXPECT_EQ(one.code, 2);
  EXPECT_NE(one.err.find("written by a data-parallel run on 2 ranks, and this run has 1"), std::string::npos)
      << one.err;
  EXPECT_NE(one.err.find("use mpirun -np 2"), std::string::npos) << one.err;
  EXPECT_TRUE(State(ranks) == before) << "the refused resume changed the checkpoint";
  const Result two = RunShell(Mpirun(2) + " train --quiet --resume '" + single.string() +
                                  "' --set run.total_timesteps=2048",
                              (tmp.path / "two").string());
  EXPECT_NE(two.code, 0);
  EXPECT_NE(two.err.find("written by a data-parallel run on 1 rank, and this run has 2"), std::string::npos)
      << two.err;
}

// --force on 2 ranks with a config the ranks cannot split (env.n_envs odd, the elliptical bonus in sync mode): the
// refusal comes before the old run is replaced, and a new directory is not created.
TEST(MpiTrainTest, AForceTheRanksCannotSplitKeepsTheOldRun) {
  TempDir tmp("dp_force");
  const fs::path run = tmp.path / "run";
  ASSERT_EQ(RunShell(Mpirun(2) + " " + Train(run, 1), (tmp.path / "first").string()).code, 0);
  const std::string before = State(run) + Slurp((run / "config.toml").string());
  for (const std::string& bad : {std::string("--set env.n_envs=15 --set ppo.batch_size=64"),
                                 std::string("--set oppo.bonus=elliptical --set run.mode=sync")}) {
    const Result r = RunShell(Mpirun(2) + " " + Train(run, 1, bad + " --force"), (tmp.path / "force").string());
    EXPECT_NE(r.code, 0) << bad;
    EXPECT_NE(r.err.find(bad.find("n_envs=15") != std::string::npos ? "env.n_envs = 15 cannot be split over 2 ranks"
                                                                   : "oppo.bonus = \"elliptical\" with run.mode"),
              std::string::npos)
        << bad << ": " << r.err;
    EXPECT_TRUE(State(run) + Slurp((run / "config.toml").string()) == before) << bad << ": the old run was replaced";
    const Result fresh = RunShell(Mpirun(2) + " " + Train(tmp.path / "new", 1, bad), (tmp.path / "new").string());
    EXPECT_NE(fresh.code, 0) << bad;
    EXPECT_FALSE(fs::exists(tmp.path / "new")) << bad;
  }
}

// A 24-update run on 2 ranks started in the background; `signal` goes to rank `rank` once the run has written its
// first checkpoint. Then the job must end (`expected` exit code, or any nonzero when -1) short of its budget, and
// the same run resumed on 2 ranks must reach the bits of the same run left alone.
void InterruptResumeAndCompare(const std::string& name, int rank, int signal, int expected,
                               const std::string& mpi_flags) {
  TempDir tmp(name);
  const fs::path ref = tmp.path / "ref", run = tmp.path / "run";
  const int updates = 24;
  ASSERT_EQ(RunShell(Mpirun(2) + " " + Train(ref, updates), (tmp.path / "ref").string()).code, 0);
  {
    Launch job(Mpirun(2, mpi_flags) + " " + Train(run, updates), tmp.path / "job");
    int victim = 0;
    for (const auto until = std::chrono::steady_clock::now() + 30s;
         victim == 0 && std::chrono::steady_clock::now() < until; std::this_thread::sleep_for(2ms)) {
      if (fs::exists(Latest(run))) victim = RankPid(run.string(), rank);
    }
    ASSERT_GT(victim, 0) << "rank " << rank << " never got past its first checkpoint: " << job.err();
    ASSERT_EQ(::kill(victim, signal), 0);
    const int code = job.Wait(60s);
    ASSERT_NE(code, -1) << "the job hung after the signal";
    if (expected >= 0) {
      EXPECT_EQ(code, expected) << job.err();
      EXPECT_NE(job.err().find("Resume with: mpirun -np 2 gridppo train --resume"), std::string::npos) << job.err();
    } else {
      EXPECT_NE(code, 0);
    }
  }
  ASSERT_TRUE(fs::exists(Latest(run)));
  const int64_t reached = gridppo::ppo::ReadCheckpointProgress(Latest(run).string()).timesteps;
  EXPECT_LT(reached, 1024 * updates) << "the signal came after the run had finished";
  const Result again = RunShell(Mpirun(2) + " train --quiet --resume '" + run.string() + "'", (tmp.path / "again").string());
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_TRUE(State(run) == State(ref)) << "resumed from " << reached << " timesteps";
  EXPECT_EQ(EvalWithoutSeconds(run), EvalWithoutSeconds(ref));
}

TEST(MpiTrainTest, AKilledRankEndsTheJobAndTheRunResumesToTheUninterruptedBits) {
  // The survivor is blocked in a collective: mpirun's SIGTERM cannot stop it cleanly, its SIGKILL ends it.
  InterruptResumeAndCompare("dp_killed", 1, SIGKILL, -1, "--mca odls_base_sigkill_timeout 5");
}

// SIGTERM to rank 0 alone: rank 1 sees no signal, yet both stop after the same update, checkpoint and exit 143.
TEST(MpiTrainTest, AStopSignalOnOneRankStopsEveryRankAfterTheSameUpdate) {
  InterruptResumeAndCompare("dp_stopped", 0, SIGTERM, 143, "");
}

}  // namespace
