// Reliability: a refused invocation has no side effect. The built `gridppo` is given what it must refuse (a config the
// learner would refuse with --force, a directory that is no run or not only a run, empty and contradictory values, a
// user's file where a sweep writes its table) and the test checks the message, the exit code and that every file and
// directory is as it was: nothing replaced, created, locked or trained.
#include <map>

#include "reliability_support.h"

namespace gridppo::reliability_test {
namespace {

bool SideEffectHas(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Every path under dir (directories included) with each regular file's bytes: a snapshot to compare.
std::map<std::string, std::string> SideEffectTree(const fs::path& dir) {
  std::map<std::string, std::string> t;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    t[rel] = e.is_regular_file() ? Slurp(e.path()) : std::string("(dir)");
  }
  return t;
}

// `cd DIR && gridppo ARGS`: exit code and stderr, for the commands whose default output lands in the current
// directory.
int SideEffectRunIn(const fs::path& dir, const std::string& args, const fs::path& logs, std::string* err) {
  const std::string line = "cd '" + dir.string() + "' && '" + GRIDPPO_CLI + "' " + args + " >'" + logs.string() +
                           ".out' 2>'" + logs.string() + ".err'";
  const int status = std::system(line.c_str());
  *err = Slurp(logs.string() + ".err");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A rollout that needs far more memory than any host has: the learner's memory budget refuses it.
const std::vector<std::string> kTooBig = {"--set", "env.n_envs=65536", "--set", "ppo.n_steps=16384", "--set",
                                          "ppo.batch_size=65536"};

TEST(ReliabilitySideEffectsTest, ForceWithARefusedConfigKeepsTheOldRunAndANewDirIsNotCreated) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::string err;
  ASSERT_EQ(RunCli(SmallRun(run, 1024), tmp / "first", &err), 0) << err;
  const auto before = SideEffectTree(run);
  std::vector<std::string> args = SmallRun(run, 1024);
  args.push_back("--force");
  args.insert(args.end(), kTooBig.begin(), kTooBig.end());
  EXPECT_EQ(RunCli(args, tmp / "force", &err), 2);
  EXPECT_TRUE(SideEffectHas(err, "env.n_envs * ppo.n_steps = 65536 * 16384")) << err;
  EXPECT_TRUE(SideEffectTree(run) == before) << "the refused --force changed the old run";
  for (const auto& e : fs::directory_iterator(tmp.path())) {
    EXPECT_EQ(e.path().filename().string().find(".replaced-"), std::string::npos) << e.path();
  }

  // A new directory: the refusal leaves none behind.
  args = SmallRun(tmp / "new", 1024);
  args.insert(args.end(), kTooBig.begin(), kTooBig.end());
  EXPECT_EQ(RunCli(args, tmp / "new", &err), 2);
  EXPECT_FALSE(fs::exists(tmp / "new"));
}

TEST(ReliabilitySideEffectsTest, ForceReplacesOnlyAWholeRunByItsMarker) {
  TempDir tmp;
  std::string err;
  // A config.toml is no run: the user's files beside it stay.
  const fs::path fake = tmp / "fake";
  fs::create_directories(fake / "mine");
  WriteFile(fake / "config.toml", "[run]\nseed = 1\n");
  WriteFile(fake / "notes.txt", "mine");
  WriteFile(fake / "mine" / "data.bin", "mine too");
  const auto fake_before = SideEffectTree(fake);
  std::vector<std::string> force = SmallRun(fake, 1024);
  force.push_back("--force");
  EXPECT_EQ(RunCli(force, tmp / "fake", &err), 2);
  EXPECT_TRUE(SideEffectHas(err, "run directory " + fake.string() + " is not empty and holds no gridppo run")) << err;
  EXPECT_TRUE(SideEffectTree(fake) == fake_before);

  // A run with a user's file in it is not replaced either, and the message names the file.
  const fs::path run = tmp / "run";
  ASSERT_EQ(RunCli(SmallRun(run, 1024), tmp / "first", &err), 0) << err;
  EXPECT_TRUE(fs::is_regular_file(run / ".gridppo-run"));
  WriteFile(run / "checkpoints" / "mine.safetensors", "mine");
  const auto run_before = SideEffectTree(run);
  force = SmallRun(run, 1024);
  force.push_back("--force");
  EXPECT_EQ(RunCli(force, tmp / "user_file", &err), 2);
  EXPECT_TRUE(SideEffectHas(err, "--force: " + run.string() + " holds " + (run / "checkpoints" / "mine.safetensors").string() +
                       ", which is not a file of a gridppo run")) << err;
  EXPECT_TRUE(SideEffectTree(run) == run_before);
  // Once it is moved away, the run is replaced whole.
  fs::remove(run / "checkpoints" / "mine.safetensors");
  EXPECT_EQ(RunCli(force, tmp / "force", &err), 0) << err;
  EXPECT_TRUE(fs::is_regular_file(run / ".gridppo-run"));
}

TEST(ReliabilitySideEffectsTest, ARefusedOutWritesNoLockAndSuggestsNoResume) {
  TempDir tmp;
  std::string err;
  // A directory of the user's own, with a .lock of theirs: neither it nor anything else is written.
  const fs::path user = tmp / "user";
  fs::create_directories(user);
  WriteFile(user / ".lock", "the user's lock");
  WriteFile(user / "a.txt", "a");
  const auto before = SideEffectTree(user);
  EXPECT_EQ(RunCli(SmallRun(user, 1024), tmp / "user", &err), 2);
  EXPECT_TRUE(SideEffectHas(err, "run directory " + user.string() + " is not empty and holds no gridppo run")) << err;
  EXPECT_FALSE(SideEffectHas(err, "--resume")) << err;
  EXPECT_TRUE(SideEffectTree(user) == before);
  // Only a .lock (of the user's) is not empty either.
  fs::remove(user / "a.txt");
  EXPECT_EQ(RunCli(SmallRun(user, 1024), tmp / "lock_only", &err), 2);
  EXPECT_EQ(Slurp(user / ".lock"), "the user's lock");
  EXPECT_FALSE(fs::exists(user / ".gridppo-run"));
  // The sweeps claim their run directories the same way: nothing trains, nothing is written.
  const fs::path rep = tmp / "rep";
  fs::create_directories(rep / "phase1" / "seed1");
  WriteFile(rep / "phase1" / "seed1" / "mine.txt", "mine");
  const auto rep_before = SideEffectTree(rep);
  EXPECT_EQ(RunCli({"reproduce", "--phases", "phase1", "--seeds", "1", "--out", rep.string(), "--quiet"},
                   tmp / "rep", &err),
            2);
  EXPECT_TRUE(SideEffectHas(err, (rep / "phase1" / "seed1").string() + " is not empty and holds no run")) << err;
  EXPECT_TRUE(SideEffectTree(rep) == rep_before);
}

TEST(ReliabilitySideEffectsTest, EmptyAndContradictoryValuesAreRefusedBeforeAnythingIsWritten) {
  TempDir tmp;
  const fs::path cwd = tmp / "cwd";
  fs::create_directories(cwd);
  const std::string out = (tmp / "out").string();
  const struct {
    std::string args, message;
  } cases[] = {
      {"reproduce --out '' --phases phase1 --seeds 1 --quiet", "--out: must name a directory (got '')"},
      {"ablate --out '' --seeds 1 --quiet", "--out: must name a directory (got '')"},
      {"reproduce --phases '' --seeds 1 --quiet --out '" + out + "'", "--phases: must be a comma-separated list with no empty entry (got '')"},
      {"ablate --groups '' --seeds 1 --quiet --out '" + out + "'", "--groups: must be a comma-separated list with no empty entry (got '')"},
      {"train --config '' --print-config", "--config: must name a TOML file (got '')"},
      {"train --config '' --out '" + out + "'", "--config: must name a TOML file (got '')"},
      {"render --seed 1 --out ''", "--out: must name a file (got '')"},
      {"render --checkpoint '' --out x.gif", "--checkpoint: must name a run directory or checkpoint (got '')"},
      {"train --set run.name= --print-config",
       "--set run.name=: run.name must not be empty (got \"\"); leave it out to name the run after its preset"},
      {"train --set 'run.name=\"\"' --out '" + out + "'",
       "--set run.name=\"\": run.name must not be empty (got \"\"); leave it out to name the run after its preset"},
      {"reproduce --set run.seed=5 --phases phase1 --seeds 1 --quiet --out '" + out + "'",
       "--set run.seed=5: reproduce sets run.seed for every run itself (seeds 1..N: use --seeds N)"},
      {"reproduce --set run.eval_episodes=3 --phases phase1 --seeds 1 --quiet --out '" + out + "'",
       "--set run.eval_episodes=3: reproduce sets run.eval_episodes for every run itself (use --episodes)"},
      {"ablate --set ' run.seed =2' --seeds 1 --quiet --out '" + out + "'",
       "--set  run.seed =2: ablate sets run.seed for every run itself (seeds 1..N: use --seeds N)"},
      {"ablate --set run.name=x --seeds 1 --quiet --out '" + out + "'",
       "--set run.name=x: ablate sets run.name for every run itself (each run is named after its variant)"},
  };
  int k = 0;
  for (const auto& c : cases) {
    std::string err;
    EXPECT_EQ(SideEffectRunIn(cwd, c.args, tmp / ("case" + std::to_string(k++)), &err), 2) << c.args;
    EXPECT_EQ(err, "gridppo: error: " + c.message + "\n") << c.args;
    EXPECT_TRUE(fs::is_empty(cwd)) << c.args << ": wrote into the current directory";
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

TEST(ReliabilitySideEffectsTest, SweepsReplaceOnlyTheTablesTheyWrote) {
  TempDir tmp;
  std::string err;
  // A user's table where reproduce and ablate write theirs: refused before anything trains.
  const fs::path rep = tmp / "rep";
  fs::create_directories(rep);
  WriteFile(rep / "results.csv", "the user's results");
  const std::vector<std::string> reproduce = {
      "reproduce", "--phases", "phase1", "--seeds", "1", "--episodes", "5", "--jobs", "1", "--quiet",
      "--set", "env.size=5", "--set", "ppo.n_steps=64", "--set", "run.total_timesteps=64",
      "--out", rep.string()};
  EXPECT_EQ(RunCli(reproduce, tmp / "user_csv", &err), 2);
  EXPECT_EQ(err, "gridppo: error: " + (rep / "results.csv").string() +
                     " exists and is not the file a gridppo sweep wrote there (not in " +
                     (rep / ".gridppo-outputs").string() +
                     "): it is not replaced; move it away or choose another --out\n");
  EXPECT_EQ(Slurp(rep / "results.csv"), "the user's results");
  EXPECT_FALSE(fs::exists(rep / "phase1"));
  const fs::path abl = tmp / "abl";
  fs::create_directories(abl);
  WriteFile(abl / "ablation.csv", "the user's ablation");
  EXPECT_EQ(RunCli({"ablate", "--seeds", "1", "--quiet", "--out", abl.string()}, tmp / "user_abl", &err), 2);
  EXPECT_TRUE(SideEffectHas(err, (abl / "ablation.csv").string() + " exists and is not the file a gridppo sweep wrote")) << err;
  EXPECT_EQ(SideEffectTree(abl), (std::map<std::string, std::string>{{"ablation.csv", "the user's ablation"}}));

  // Its own tables a sweep replaces (the same command again: the run is complete and read back) ...
  fs::remove(rep / "results.csv");
  ASSERT_EQ(RunCli(reproduce, tmp / "first", &err), 0) << err;
  ASSERT_TRUE(fs::exists(rep / "results.md"));
  ASSERT_EQ(RunCli(reproduce, tmp / "again", &err), 0) << err;
  // ... but not once the user has edited one.
  WriteFile(rep / "results.md", Slurp(rep / "results.md") + "my notes\n");
  EXPECT_EQ(RunCli(reproduce, tmp / "edited", &err), 2);
  EXPECT_TRUE(SideEffectHas(err, (rep / "results.md").string() + " exists and is not the file a gridppo sweep wrote there "
                       "(changed since)")) << err;
  EXPECT_TRUE(SideEffectHas(Slurp(rep / "results.md"), "my notes\n"));
}

}  // namespace
}  // namespace gridppo::reliability_test
