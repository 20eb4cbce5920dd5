// ProgressLogger and EpisodeInfoBuffer: fixed CSV columns, empty cells for missing keys, SB3's console table.
#include "ppo/progress_logger.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "temp_path.h"

namespace gridppo::ppo {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(EpisodeInfoBufferTest, KeepsTheLastHundredEpisodes) {
  EpisodeInfoBuffer buf;
  EXPECT_TRUE(std::isnan(buf.MeanReturn()));
  for (int i = 0; i < 150; ++i) buf.Add(i, 2 * i);
  EXPECT_EQ(buf.returns().size(), 100u);
  EXPECT_DOUBLE_EQ(buf.MeanReturn(), (50 + 149) / 2.0);
  EXPECT_DOUBLE_EQ(buf.MeanLength(), 50 + 149);
}

TEST(ProgressLoggerTest, WritesFixedColumnsAndLeavesMissingCellsEmpty) {
  const std::string path = test::TempPath("progress.csv");
  {
    ProgressLogger log({"time/total_timesteps", "train/loss"}, path, false, 0);
    log.Record("time/total_timesteps", 2048);
    log.Record("train/loss", 0.5);
    log.Dump();
    log.Record("time/total_timesteps", 4096);
    log.Dump();
  }
  EXPECT_EQ(ReadFile(path), "time/total_timesteps,train/loss\n2048,0.5\n4096,\n");
  {
    ProgressLogger log({"time/total_timesteps", "train/loss"}, path, true, 0);
    log.Record("train/loss", 0.25);
    log.Dump();
  }
  EXPECT_EQ(ReadFile(path), "time/total_timesteps,train/loss\n2048,0.5\n4096,\n,0.25\n");
  std::filesystem::remove(path);
}

TEST(ProgressLoggerTest, UnwritablePathNamesTheFile) {
  try {
    ProgressLogger log({"a"}, "/nonexistent-dir/progress.csv", false, 0);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cannot open /nonexistent-dir/progress.csv for writing: No such file or directory");
  }
}

TEST(ProgressLoggerTest, ConsoleTableGroupsSectionsLikeSb3) {
  const std::string table =
      ProgressLogger::FormatTable({{"rollout/ep_len_mean", 400}, {"time/fps", 934}, {"train/loss", 0.012345}});
  EXPECT_EQ(table,
            "---------------------------\n"
            "| rollout/       |        |\n"
            "|    ep_len_mean | 400    |\n"
            "| time/          |        |\n"
            "|    fps         | 934    |\n"
            "| train/         |        |\n"
            "|    loss        | 0.0123 |\n"
            "---------------------------\n");
}

}  // namespace
}  // namespace gridppo::ppo
