// Reliability: SIGKILL at pseudo-random moments of the real `gridppo`, then resume bit-exactly.
// The moments come from a fixed-seed generator scaled by the measured length of an uninterrupted run, so the test
// is reproducible in intent though not in the exact instruction a kill lands on, which is the point.
#include "reliability_support.h"

namespace gridppo::reliability_test {
namespace {

// ---------------------------------------------------------------------------------------------------------------
// SIGKILL at pseudo-random moments, then resume: the final checkpoint equals an uninterrupted run's byte for byte
// (but for its wall-clock times).

// The Release stage lands 20 kills. Under ASan+UBSan every run is about 30 times slower, so that stage lands 2: the
// same code paths (a kill, a resume from the checkpoint it left, an evaluation of it) checked for memory errors,
// without the one test holding up the suite for minutes.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kKills = 2;
#else
constexpr int kKills = 20;
#endif

TEST(ReliabilityKillTest, SigkillAtRandomMomentsThenResumeIsBitExact) {
  TempDir tmp;
  const fs::path ref = tmp / "reference";
  const auto t0 = std::chrono::steady_clock::now();
  std::string err;
  ASSERT_EQ(RunCli(SmallRun(ref), tmp / "ref", &err), 0) << err;
  const double ref_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Every byte of the run's state but its wall-clock training times (ppo::RunStateBytes).
  const std::string ref_latest = ppo::RunStateBytes(Latest(ref).string());
  const std::string ref_best = ppo::RunStateBytes((ref / "checkpoints" / "best.safetensors").string());
  ASSERT_FALSE(ref_latest.empty());

  std::mt19937_64 rng(20240613);  // fixed: the kill schedule never comes from the clock
  std::uniform_real_distribution<double> moment(0.0, 1.0);
  int landed = 0, chains = 0, no_checkpoint_restarts = 0;
  while (landed < kKills) {
    const fs::path run = tmp / ("chain" + std::to_string(chains++));
    bool done = false;
    for (int kills_in_chain = 0; !done; ++kills_in_chain) {
      const bool resume = fs::exists(Latest(run));
      std::vector<std::string> args = resume ? std::vector<std::string>{"train", "--resume", run.string(), "--quiet"}
                                             : SmallRun(run);
      // Killed before its first checkpoint, the run has nothing to resume: it starts again, replacing what is there.
      if (!resume) args.push_back("--force");
      Child c(args, tmp / "child");
      if (kills_in_chain < 3) {
        // A moment within the uninterrupted run's length; a resumed run is shorter, so some kills come too late.
        const auto delay = std::chrono::duration<double>(moment(rng) * ref_seconds);
        const auto until = std::chrono::steady_clock::now() + delay;
        while (std::chrono::steady_clock::now() < until && !c.Exited()) std::this_thread::sleep_for(1ms);
        if (!c.Exited()) {
          c.Signal(SIGKILL);
          const int code = c.Wait();
          if (!c.KilledBySignal()) {
            // The run finished between the check and the signal: the kill came too late, like the ones above.
            ASSERT_EQ(code, 0) << c.err();
            done = true;
            continue;
          }
          ++landed;
          if (fs::exists(Latest(run))) {
            ExpectEvalLoads(run, tmp);
          } else {
            ++no_checkpoint_restarts;
          }
          continue;
        }
      }
      ASSERT_EQ(c.Wait(), 0) << c.err();
      done = true;
    }
    EXPECT_TRUE(ppo::RunStateBytes(Latest(run).string()) == ref_latest) << run << ": final checkpoint differs from the uninterrupted run";
    EXPECT_TRUE(ppo::RunStateBytes((run / "checkpoints" / "best.safetensors").string()) == ref_best) << run << ": best checkpoint differs";
    // Resume cut progress.csv back to each checkpoint, so every update has exactly one row.
    EXPECT_EQ(ProgressIterations(run), OneTo(32)) << run;
    for (const auto& e : fs::directory_iterator(run / "checkpoints")) {
      EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << "stale temp file " << e.path();
    }
  }
  std::printf("[ kills ] %d SIGKILLs landed over %d chains (%d before any checkpoint); reference run %.2f s\n", landed,
              chains, no_checkpoint_restarts, ref_seconds);
}


}  // namespace
}  // namespace gridppo::reliability_test
