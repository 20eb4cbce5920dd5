// `mpirun -np 2 gridppo reproduce ...` against the same sweep in one process: the ranks split the runs, rank 0
// writes the outputs, and every run's state is the same bits as the single process's. Then the failure paths: a
// rank killed mid-sweep (mpirun ends the job; the missing runs are listed; the same command again finishes only
// those), a rank that hangs (the others give up after --rank-timeout instead of waiting forever), and a command
// that is no sweep, refused on several ranks.
//
// Each test starts mpirun from this (non-MPI) process. CI runs as root, which Open MPI refuses unless told
// otherwise: Mpirun() sets OMPI_ALLOW_RUN_AS_ROOT(_CONFIRM), and --oversubscribe lets 2 ranks share fewer
// cores. Budgets are tiny: the whole file runs in a few seconds of training.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cli_runner.h"
#include "mpi_launch.h"
#include "ppo/checkpoint.h"

namespace {

namespace fs = std::filesystem;
using gridppo::testing_cli::Result;
using gridppo::testing_cli::RunCli;
using gridppo::testing_cli::RunShell;
using gridppo::testing_cli::Slurp;
using gridppo::testing_mpi::Launch;
using gridppo::testing_mpi::Mpirun;
using gridppo::testing_mpi::TempDir;
using namespace std::chrono_literals;

// 2 phases x 2 seeds = 4 runs. `timesteps` sets each run's length (n_steps 64 x 1 env = 64 per update).
std::string Sweep(const fs::path& out, int timesteps, const std::string& extra = "") {
  return "reproduce --phases phase1,phase2 --seeds 2 --episodes 10 --jobs 1 --set ppo.n_steps=64 "
         "--set ppo.batch_size=64 --set run.checkpoint_every=1 --set run.total_timesteps=" +
         std::to_string(timesteps) + " --quiet " + extra + " --out '" + out.string() + "'";
}
const std::vector<std::string> kRuns = {"phase1/seed1", "phase1/seed2", "phase2/seed1", "phase2/seed2"};

// A text with its timings blanked: the table's and CSV's seconds differ from one run to the next, nothing else may.
std::string WithoutTimes(std::string s) {
  s = std::regex_replace(s, std::regex(R"(wall time [0-9.]+ s)"), "wall time T s");
  return s;
}
std::string TableWithoutTimes(const std::string& md) {
  std::string out;
  std::istringstream in(md);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| phase", 0) == 0 && line.find("train time") == std::string::npos) {
      // "| phase1 | 1.23 ± 0.04 | ...": the train-time cell.
      const size_t a = line.find('|', 1), b = line.find('|', a + 1);
      line = line.substr(0, a + 1) + " T " + line.substr(b);
    }
    out += WithoutTimes(line) + "\n";
  }
  return out;
}
std::string CsvWithoutTimes(const std::string& csv) {
  std::string out;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    // phase,seed,train_seconds,...: the third cell.
    const size_t a = line.find(','), b = line.find(',', a + 1), c = line.find(',', b + 1);
    out += line.substr(0, b + 1) + "T" + line.substr(c) + "\n";
  }
  return out;
}

// eval.json with its wall-clock "seconds" blanked.
std::string WithoutSeconds(const std::string& json) {
  return std::regex_replace(json, std::regex(R"("seconds": [-+.0-9eE]+)"), R"("seconds": T)");
}

fs::path Latest(const fs::path& run) { return run / "checkpoints" / "latest.safetensors"; }

// Every run's final state (all but wall-clock times) and evaluation in `a` equal `b`'s, byte for byte.
void ExpectSameRuns(const fs::path& a, const fs::path& b) {
  for (const std::string& run : kRuns) {
    ASSERT_TRUE(fs::exists(Latest(a / run))) << a / run;
    ASSERT_TRUE(fs::exists(Latest(b / run))) << b / run;
    EXPECT_TRUE(gridppo::ppo::RunStateBytes(Latest(a / run).string()) ==
                gridppo::ppo::RunStateBytes(Latest(b / run).string()))
        << run << ": final checkpoint differs";
    EXPECT_EQ(WithoutSeconds(Slurp((a / run / "eval.json").string())),
              WithoutSeconds(Slurp((b / run / "eval.json").string())))
        << run;
  }
}

int LockOwner(const fs::path& run) {
  std::ifstream in(run / ".lock");
  int pid = 0;
  in >> pid;
  return pid;
}

// The pid of the MPI rank `rank` among the run directories' lock owners (read from the rank's environment).
int RankPid(const fs::path& out, int rank) {
  for (const std::string& run : kRuns) {
    const int pid = LockOwner(out / run);
    if (pid <= 0) continue;
    const std::string env = Slurp("/proc/" + std::to_string(pid) + "/environ");
    if (env.find("OMPI_COMM_WORLD_RANK=" + std::to_string(rank) + '\0') != std::string::npos) return pid;
  }
  return 0;
}

// Waits until rank `rank` holds a run that has checkpointed at least once, and returns its pid (0 on timeout).
int WaitForRankMidRun(const fs::path& out, int rank) {
  const auto until = std::chrono::steady_clock::now() + 30s;
  while (std::chrono::steady_clock::now() < until) {
    for (const std::string& run : kRuns) {
      const int pid = LockOwner(out / run);
      if (pid <= 0 || !fs::exists(Latest(out / run)) || fs::exists(out / run / "eval.json")) continue;
      if (RankPid(out, rank) == pid) return pid;
    }
    std::this_thread::sleep_for(2ms);
  }
  return 0;
}

TEST(MpiSweepTest, TwoRanksGiveTheSingleProcessRunsAndTables) {
  TempDir tmp("equivalence");
  const fs::path single = tmp.path / "single", ranks = tmp.path / "ranks";
  const Result a = RunCli(Sweep(single, 512));
  ASSERT_EQ(a.code, 0) << a.err;
  const Result b = RunShell(Mpirun(2) + " " + Sweep(ranks, 512), tmp.path / "mpirun");
  ASSERT_EQ(b.code, 0) << b.err;
  ExpectSameRuns(single, ranks);
  // Both ranks trained: the runs' lock files name two different processes.
  std::set<int> owners;
  for (const std::string& run : kRuns) owners.insert(LockOwner(ranks / run));
  EXPECT_EQ(owners.size(), 2u) << "the runs were not spread over the two ranks";
  // Rank 0 alone printed the table, the same as the single process's but for the timings.
  EXPECT_EQ(TableWithoutTimes(b.out), TableWithoutTimes(a.out));
  EXPECT_EQ(TableWithoutTimes(Slurp((ranks / "results.md").string())), TableWithoutTimes(a.out));
  EXPECT_EQ(CsvWithoutTimes(Slurp((ranks / "results.csv").string())),
            CsvWithoutTimes(Slurp((single / "results.csv").string())));
  EXPECT_TRUE(fs::exists(ranks / "results.json"));
  EXPECT_GT(fs::file_size(ranks / "reproduce.png"), 0u);
}

TEST(MpiSweepTest, AKilledRankEndsTheJobAndTheSameCommandFinishesOnlyTheMissingRuns) {
  TempDir tmp("killed");
  const fs::path single = tmp.path / "single", ranks = tmp.path / "ranks";
  const int steps = 2048;
  const Result ref = RunCli(Sweep(single, steps));
  ASSERT_EQ(ref.code, 0) << ref.err;
  // Open MPI's default when a rank dies: SIGTERM to the others, SIGKILL 1 s later. Rank 0 stops its session at the
  // next update, checkpoints and lists the missing runs. A second was too little on a loaded CI machine, so the job
  // gets the grace period the README suggests for loaded machines.
  const std::string job = Mpirun(2, "--mca odls_base_sigkill_timeout 5") + " " + Sweep(ranks, steps);
  {
    Launch run(job, tmp.path / "first");
    const int victim = WaitForRankMidRun(ranks, 1);
    ASSERT_GT(victim, 0) << "rank 1 never got mid-run: " << run.err();
    ASSERT_EQ(::kill(victim, SIGKILL), 0);
    const int code = run.Wait(60s);
    ASSERT_NE(code, -1) << "the job hung after a rank died";
    EXPECT_NE(code, 0);
    const std::string err = run.err();
    EXPECT_NE(err.find("runs missing:"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(ranks / "results.md")) << "a partial sweep wrote its table";
  }
  int complete_before = 0;
  for (const std::string& run : kRuns) complete_before += fs::exists(ranks / run / "eval.json");
  ASSERT_LT(complete_before, 4);
  const Result again = RunShell(Mpirun(2) + " " + Sweep(ranks, steps), tmp.path / "again");
  ASSERT_EQ(again.code, 0) << again.err;
  ExpectSameRuns(single, ranks);
  EXPECT_NE(again.out.find(std::to_string(complete_before) + " runs complete from an earlier reproduce"),
            std::string::npos)
      << again.out;
}

TEST(MpiSweepTest, AHungRankIsGivenUpOnAfterTheRankTimeoutWithTheMissingRunsListed) {
  TempDir tmp("hung");
  const fs::path ranks = tmp.path / "ranks";
  Launch run(Mpirun(2) + " " + Sweep(ranks, 2048, "--rank-timeout 2"), tmp.path / "job");
  const int victim = WaitForRankMidRun(ranks, 1);
  ASSERT_GT(victim, 0) << "rank 1 never got mid-run: " << run.err();
  ASSERT_EQ(::kill(victim, SIGSTOP), 0);  // alive but making no progress: nothing tells mpirun
  const int code = run.Wait(60s);
  ::kill(victim, SIGKILL);  // in case the job's end left it stopped
  ASSERT_NE(code, -1) << "rank 0 waited forever for a hung rank";
  EXPECT_EQ(code, 2);
  const std::string err = run.err();
  EXPECT_NE(err.find("rank 0 of 2 gave up waiting for the other ranks (no run changed on disk for 2 s)"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("runs missing:"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(ranks / "results.md"));
}

}  // namespace

namespace {

// Two ranks of `render` would both write one GIF: refused before anything is written.
TEST(MpiSweepTest, CommandsOtherThanTheSweepsAndTrainAreRefusedOnSeveralRanks) {
  TempDir tmp("render");
  const fs::path gif = tmp.path / "episode.gif";
  const Result r = RunShell(Mpirun(2) + " render --episodes 1 --out '" + gif.string() + "'", tmp.path / "log");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("gridppo: error: only train, reproduce and ablate run across MPI ranks (got 'render' on 2 "
                       "ranks); run it without mpirun/srun\n"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(gif));
}

}  // namespace
