// Reliability: a full disk (a file-size limit, a tiny tmpfs) fails the write cleanly and keeps the checkpoint.
#include "reliability_support.h"

namespace gridppo::reliability_test {
namespace {

// ---------------------------------------------------------------------------------------------------------------
// A full disk: the write fails with a clear error, and the previous checkpoint is still there and loads.

// Finishes a 2-update run, then raises its budget in config.toml so that a resume has more checkpoints to write.
void PrepareExtendableRun(const fs::path& run, const fs::path& logs) {
  std::string err;
  ASSERT_EQ(RunCli(SmallRun(run, 512), logs / "prep", &err), 0) << err;
  std::string cfg = Slurp(run / "config.toml");
  const std::string from = "total_timesteps = 512\n";
  ASSERT_NE(cfg.find(from), std::string::npos);
  cfg.replace(cfg.find(from), from.size(), "total_timesteps = 2048\n");
  WriteFile(run / "config.toml", cfg);
}

void ExpectPreviousCheckpointKept(const fs::path& run, const std::string& before, const fs::path& logs) {
  EXPECT_TRUE(Slurp(Latest(run)) == before) << "latest.safetensors changed";
  EXPECT_EQ(LoadedUpdate(Latest(run)), 2);
  ExpectEvalLoads(run, logs);
  for (const auto& e : fs::directory_iterator(run / "checkpoints")) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << "temp file left " << e.path();
  }
}

TEST(ReliabilityDiskTest, FileSizeLimitMakesTheCheckpointWriteFailCleanly) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  PrepareExtendableRun(run, tmp);
  const std::string before = Slurp(Latest(run));
  ASSERT_GT(before.size(), 100'000u);
  SpawnOptions o;
  o.file_size_limit = 100'000;  // below one checkpoint, far above config.toml and progress.csv
  std::string err;
  EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / "full", &err, o), 2);
  EXPECT_EQ(err.rfind("gridppo: error: update 3: cannot write checkpoint " + run.string() + "/checkpoints/", 0), 0u)
      << err;
  EXPECT_NE(err.find("write failed: File too large); the previous checkpoint is unchanged\n"), std::string::npos)
      << err;
  ExpectPreviousCheckpointKept(run, before, tmp);
  // With room again, the run resumes from that checkpoint and finishes.
  EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / "again", &err), 0) << err;
  EXPECT_EQ(LoadedUpdate(Latest(run)), 8);
  EXPECT_EQ(ProgressIterations(run), OneTo(8));
}

// A full disk at the very first checkpoint: there is no previous checkpoint, and the message does not claim one.
TEST(ReliabilityDiskTest, AFailedFirstCheckpointSaysThereIsNoneToKeep) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  SpawnOptions o;
  o.file_size_limit = 100'000;  // below one checkpoint, far above config.toml and progress.csv
  std::string err;
  EXPECT_EQ(RunCli(SmallRun(run, 1024), tmp / "full", &err, o), 2);
  EXPECT_EQ(err.rfind("gridppo: error: update 1: cannot write checkpoint " + run.string() + "/checkpoints/", 0), 0u)
      << err;
  EXPECT_NE(err.find("write failed: File too large); no earlier checkpoint of this run exists\n"), std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(Latest(run)));
}

// The real ENOSPC, on a tmpfs too small for the next checkpoints; needs root (mount), skipped elsewhere.
TEST(ReliabilityDiskTest, FullTmpfsGivesEnospcAndKeepsThePreviousCheckpoint) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  TempDir tmp;
  const fs::path mnt = tmp / "mnt";
  fs::create_directories(mnt);
  // Room for the first run (best, latest, update_1, update_2 and one temp file of 347 kB each) and no more.
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=1900k") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
  }
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt};
  const fs::path run = mnt / "run";
  PrepareExtendableRun(run, tmp);
  const std::string before = Slurp(Latest(run));
  std::string err;
  EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / "full", &err), 2);
  EXPECT_EQ(err.rfind("gridppo: error: update ", 0), 0u) << err;
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  EXPECT_NE(err.find("the previous checkpoint is unchanged"), std::string::npos) << err;
  ExpectPreviousCheckpointKept(run, before, tmp);
}


}  // namespace
}  // namespace gridppo::reliability_test
