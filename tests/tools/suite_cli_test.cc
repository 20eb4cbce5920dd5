// The suite from the command line: `gridppo tasks` lists every id with its Minigrid settings, `bench env --suite`
// measures a chosen few in one table, `replay` takes a gzipped suite trace, `render` draws a non-square task, and
// training with env.mission_obs feeds the mission's ints to the network.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>

#include "cli_runner.h"

namespace gridppo::testing_cli {
namespace {

TEST(SuiteCli, TasksListsEveryIdWithItsSettings) {
  const Result r = RunCli("tasks --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json tasks = nlohmann::json::parse(r.out);
  ASSERT_EQ(tasks.size(), 76u);
  EXPECT_EQ(tasks[0]["id"], "RobotToExit");
  bool found = false;
  for (const auto& t : tasks) {
    if (t["id"] != "MiniGrid-RedBlueDoors-6x6-v0") continue;
    found = true;
    EXPECT_EQ(t["family"], "RedBlueDoors");
    EXPECT_EQ(t["width"], 12);
    EXPECT_EQ(t["height"], 6);
    EXPECT_EQ(t["max_steps"], 720);
    EXPECT_EQ(t["actions"], 7);
    EXPECT_EQ(t["see_through_walls"], false);
    EXPECT_EQ(t["objects"], nlohmann::json::array({"door"}));
  }
  EXPECT_TRUE(found);
  for (const auto& t : tasks) {
    EXPECT_EQ(t["actions"], std::string(t["family"]) == "DynamicObstacles" ? 3 : 7) << t["id"];
  }
  const Result table = RunCli("tasks");
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("MiniGrid-ObstructedMaze-Full-v1            ObstructedMaze        16x16      3600       7    no  door,key,ball,box"),
            std::string::npos)
      << table.out;
}

TEST(SuiteCli, BenchSuiteMeasuresTheListedIdsInOneTable) {
  const Result r = RunCli(
      "bench env --suite --tasks MiniGrid-KeyCorridorS3R1-v0,MiniGrid-Dynamic-Obstacles-5x5-v0 --envs 64 "
      "--seconds 0.05 --repeats 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| MiniGrid-KeyCorridorS3R1-v0 | "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| MiniGrid-Dynamic-Obstacles-5x5-v0 | "), std::string::npos) << r.out;
  const nlohmann::json j = LastJsonLine(r.out);
  ASSERT_EQ(j["suite"].size(), 2u);
  EXPECT_GT(j["suite"][0]["steps_per_s"].get<double>(), 0);
  EXPECT_EQ(j["suite"][1]["compare_threads"], 2);
  ExpectErrors({{"bench env --tasks MiniGrid-Unlock-v0", "--tasks lists the ids of --suite"},
                {"bench env --suite --tasks MiniGrid-Nope-v0", "--tasks: unknown task id 'MiniGrid-Nope-v0'"}});
}

TEST(SuiteCli, ReplayTakesAGzippedSuiteTrace) {
  const std::string path = std::string(GRIDPPO_SHARED_DIR) + "/golden_suite/MiniGrid-Unlock-v0_public.jsonl.gz";
  const Result r = RunCli("replay '" + path + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 15);
  EXPECT_NE(r.out.find("\"env_id\":\"MiniGrid-Unlock-v0\""), std::string::npos);
}

TEST(SuiteCli, RenderDrawsANonSquareTask) {
  const std::string out = ::testing::TempDir() + "suite_render.png";
  const Result r = RunCli("render --task MiniGrid-KeyCorridorS3R2-v0 --seed 3 --tile-px 8 --out '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("(56x40 px, MiniGrid-KeyCorridorS3R2-v0"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(out));
  std::filesystem::remove(out);
}

TEST(SuiteCli, MissionObsWidensTheNetworksInput) {
  const std::string dir = ::testing::TempDir() + "suite_mission_obs";
  std::filesystem::remove_all(dir);
  const Result r = RunCli(
      "train --preset phase1 --set env.task=MiniGrid-GoToDoor-5x5-v0 --set env.mission_obs=true --set "
      "env.n_envs=8 --set ppo.n_steps=32 --set ppo.batch_size=64 --set run.total_timesteps=512 --set "
      "run.eval_episodes=5 --quiet --out '" + dir + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  // The first layers take the 147 image bytes and the 4 mission ints (the checkpoint's safetensors header).
  const std::string bytes = Slurp(dir + "/checkpoints/latest.safetensors");
  ASSERT_GT(bytes.size(), 8u);
  uint64_t header = 0;
  for (int i = 7; i >= 0; --i) header = header << 8 | static_cast<unsigned char>(bytes[i]);
  const nlohmann::json tensors = nlohmann::json::parse(bytes.substr(8, header));
  EXPECT_EQ(tensors["mlp_extractor.policy_net.0.weight"]["shape"], nlohmann::json::array({64, 151}));
  EXPECT_EQ(tensors["mlp_extractor.value_net.0.weight"]["shape"], nlohmann::json::array({64, 151}));
  const Result e = RunCli("eval '" + dir + "' --json --episodes 5");
  ASSERT_EQ(e.code, 0) << e.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gridppo::testing_cli
