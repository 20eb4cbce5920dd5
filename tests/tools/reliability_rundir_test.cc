// Reliability: the run directory as the unit of a run's progress. A non-empty --out is refused (or replaced whole
// with --force), a second writer is locked out, resume checks the checkpoint's identity, progress.csv and the flags it
// is given, times and progress output survive a stop and a resume, and reproduce resumes where it was interrupted.
#include <functional>

#include "reliability_support.h"

namespace gridppo::reliability_test {
namespace {

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::vector<std::string> Files(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// summary.md's "training time: X s" and "env steps/s: Y".
std::pair<double, double> SummaryTimes(const fs::path& run) {
  const std::string s = Slurp(run / "summary.md");
  const size_t t = s.find("training time: "), r = s.find("env steps/s: ");
  if (t == std::string::npos || r == std::string::npos) return {-1, -1};
  return {std::strtod(s.c_str() + t + 15, nullptr), std::strtod(s.c_str() + r + 13, nullptr)};
}

TEST(ReliabilityRunDirTest, TrainRefusesANonEmptyOutAndForceReplacesItWhole) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::string err;
  ASSERT_EQ(RunCli(SmallRun(run, 2048), tmp / "first", &err), 0) << err;
  const std::string latest = Slurp(Latest(run));
  EXPECT_EQ(RunCli(SmallRun(run, 1024), tmp / "again", &err), 2);
  EXPECT_TRUE(Has(err, "run directory " + run.string() + " is not empty: continue that run with `gridppo train "
                       "--resume " + run.string() + "`, or replace it with --force")) << err;
  EXPECT_TRUE(Slurp(Latest(run)) == latest) << "the refused run touched the old one";

  // A replacement a kill interrupted earlier left the old run aside (with its marker): the next --force removes it.
  fs::create_directories(tmp / ".run.replaced-1" / "checkpoints");
  WriteFile(tmp / ".run.replaced-1" / ".gridppo-run", "marker");
  std::vector<std::string> force = SmallRun(run, 1024);
  force.push_back("--force");
  ASSERT_EQ(RunCli(force, tmp / "force", &err), 0) << err;
  // Only the new run's 4 updates: nothing of the old run's 8 is left beside them.
  EXPECT_EQ(Files(run / "checkpoints"),
            (std::vector<std::string>{"best.safetensors", "best_score.txt", "latest.safetensors",
                                      "update_000001.safetensors", "update_000002.safetensors",
                                      "update_000003.safetensors", "update_000004.safetensors"}));
  EXPECT_EQ(ProgressIterations(run), OneTo(4));
  EXPECT_EQ(Files(tmp), (std::vector<std::string>{"again.err", "again.out", "first.err", "first.out", "force.err",
                                                  "force.out", "run"}));

  // A directory that holds no run is never removed, even with --force.
  const fs::path other = tmp / "other";
  fs::create_directories(other);
  WriteFile(other / "notes.txt", "mine");
  force = SmallRun(other, 1024);
  force.push_back("--force");
  EXPECT_EQ(RunCli(force, tmp / "other", &err), 2);
  EXPECT_TRUE(Has(err, "run directory " + other.string() + " is not empty and holds no gridppo run")) << err;
  EXPECT_EQ(Slurp(other / "notes.txt"), "mine");
}

// A kill (or a full disk) between the first update_N or best and the first latest leaves no latest: the resume
// continues from the newest whole checkpoint there is, and only a run with none at all is refused.
TEST(ReliabilityRunDirTest, ResumeWithoutLatestContinuesFromTheNewestCheckpoint) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::string err;
  ASSERT_EQ(RunCli(SmallRun(run, 2048), tmp / "first", &err), 0) << err;
  ASSERT_EQ(LoadedUpdate(Latest(run)), 8);
  const auto drop = [&run](const std::function<bool(const std::string&)>& which) {
    for (const auto& e : fs::directory_iterator(run / "checkpoints")) {
      if (which(e.path().filename().string())) fs::remove(e.path());
    }
  };
  drop([](const std::string& n) { return n == "latest.safetensors" || n > "update_000004.safetensors"; });
  EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / "from_update", &err), 0) << err;
  EXPECT_EQ(LoadedUpdate(Latest(run)), 8);
  EXPECT_EQ(ProgressIterations(run), OneTo(8));
  // Only best left.
  drop([](const std::string& n) { return n != "best.safetensors" && n != "best_score.txt"; });
  ASSERT_TRUE(fs::exists(run / "checkpoints" / "best.safetensors"));
  EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / "from_best", &err), 0) << err;
  EXPECT_EQ(LoadedUpdate(Latest(run)), 8);
  EXPECT_EQ(ProgressIterations(run), OneTo(8));
  // None at all.
  drop([](const std::string&) { return true; });
  EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / "none", &err), 2);
  EXPECT_EQ(err, "gridppo: error: cannot resume: " + (run / "checkpoints").string() +
                     " holds no checkpoint (no latest.safetensors, update_NNNNNN.safetensors or best.safetensors)\n");
}

// Started with stdout (and stderr) closed, the run's files never take descriptors 1 and 2: the --verbose table must
// not land in .lock or progress.csv, and the run resumes.
TEST(ReliabilityRunDirTest, ClosedStandardDescriptorsNeverBecomeRunFiles) {
  TempDir tmp;
  for (const std::string closed : {">&-", ">&- 2>&-", "<&- >&-"}) {
    const fs::path run = tmp / ("run" + std::to_string(closed.size()));
    std::string line = std::string("'") + GRIDPPO_CLI + "'";
    for (const std::string& a : SmallRun(run, 512)) line += " '" + a + "'";
    line += " --verbose 1 " + closed;
    const int status = std::system(line.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << closed;
    EXPECT_EQ(WEXITSTATUS(status), 0) << closed;
    const std::string csv = Slurp(run / "progress.csv");
    EXPECT_EQ(csv.rfind(ppo::LearnerLogKeys()[0], 0), 0u) << closed << ": " << csv.substr(0, 200);
    EXPECT_EQ(Slurp(run / ".lock").find_first_not_of("0123456789"), std::string::npos) << closed;
    EXPECT_EQ(ProgressIterations(run), OneTo(2)) << closed;
    std::string err;
    EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet", "--set", "run.total_timesteps=1024"},
                     tmp / "resume", &err),
              0)
        << closed << ": " << err;
    EXPECT_EQ(ProgressIterations(run), OneTo(4)) << closed;
  }
}

TEST(ReliabilityRunDirTest, ASecondWriterIsRefusedWithTheOwnersPid) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  Child owner(SmallRun(run, 1'000'000), tmp / "owner");
  ASSERT_TRUE(WaitForRows(run, 1, owner)) << owner.err();
  while (!fs::exists(Latest(run)) && !owner.Exited()) std::this_thread::sleep_for(5ms);
  const std::string in_use = "run directory " + run.string() + " is in use by pid " + std::to_string(owner.pid());
  std::string err;
  EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / "resume", &err), 2);
  EXPECT_TRUE(Has(err, in_use)) << err;
  std::vector<std::string> force = SmallRun(run, 1024);
  force.push_back("--force");
  EXPECT_EQ(RunCli(force, tmp / "force", &err), 2);
  EXPECT_TRUE(Has(err, in_use)) << err;
  // An eval of the run writes its eval.json: it must not race the training that will write the final one.
  EXPECT_EQ(RunCli({"eval", run.string(), "--episodes", "1", "--quiet"}, tmp / "eval", &err), 2);
  EXPECT_TRUE(Has(err, in_use)) << err;
  EXPECT_FALSE(fs::exists(run / "eval.json"));
  EXPECT_FALSE(owner.Exited()) << owner.err();
  owner.Signal(SIGINT);
  EXPECT_EQ(owner.Wait(), 130) << owner.err();
  EXPECT_EQ(ProgressIterations(run), OneTo(LoadedUpdate(Latest(run))));

  EXPECT_EQ(RunCli({"reproduce", "--phases", "phase1,phase1", "--seeds", "1", "--out", (tmp / "rep").string(),
                    "--quiet"},
                   tmp / "dup", &err),
            2);
  EXPECT_TRUE(Has(err, "--phases lists phase1 twice")) << err;
  EXPECT_FALSE(fs::exists(tmp / "rep"));
}

TEST(ReliabilityRunDirTest, ResumeRefusesAnotherRunsCheckpointOrConfigNamingBoth) {
  TempDir tmp;
  const fs::path a = tmp / "a", b = tmp / "b";
  std::string err;
  std::vector<std::string> args_b = SmallRun(b, 1024);
  args_b.insert(args_b.end(), {"--seed", "2"});
  ASSERT_EQ(RunCli(SmallRun(a, 1024), tmp / "a", &err), 0) << err;
  ASSERT_EQ(RunCli(args_b, tmp / "b", &err), 0) << err;
  const ppo::RunIdentity id_a = ppo::ReadCheckpointProgress(Latest(a).string()).identity;
  const ppo::RunIdentity id_b = ppo::ReadCheckpointProgress(Latest(b).string()).identity;
  EXPECT_NE(id_a.seed, 2);
  EXPECT_EQ(id_b.seed, 2);
  const std::string a_latest = Slurp(Latest(a)), a_config = Slurp(a / "config.toml");

  // b's checkpoint in a.
  fs::copy_file(Latest(b), Latest(a), fs::copy_options::overwrite_existing);
  EXPECT_EQ(RunCli({"train", "--resume", a.string(), "--quiet"}, tmp / "swap", &err), 2);
  EXPECT_TRUE(Has(err, "cannot resume: " + Latest(a).string() + " is another run's checkpoint (" +
                           ppo::Describe(id_b) + ") than " + (a / "config.toml").string() + " (" +
                           ppo::Describe(id_a) + ")"))
      << err;
  // b's config.toml over a's checkpoint.
  WriteFile(Latest(a), a_latest);
  fs::copy_file(b / "config.toml", a / "config.toml", fs::copy_options::overwrite_existing);
  EXPECT_EQ(RunCli({"train", "--resume", a.string(), "--quiet"}, tmp / "config", &err), 2);
  EXPECT_TRUE(Has(err, ppo::Describe(id_a)) && Has(err, ppo::Describe(id_b))) << err;
  // A smaller budget in config.toml, which the checkpoint is past.
  std::string smaller = a_config;
  const size_t at = smaller.find("total_timesteps = 1024");
  ASSERT_NE(at, std::string::npos) << smaller;
  smaller.replace(at, 22, "total_timesteps = 512");
  WriteFile(a / "config.toml", smaller);
  EXPECT_EQ(RunCli({"train", "--resume", a.string(), "--quiet"}, tmp / "budget", &err), 2);
  EXPECT_TRUE(Has(err, "cannot resume: " + Latest(a).string() + " is at 1024 timesteps, past the run's budget of 512 "
                       "(run.total_timesteps = 512)")) << err;
  EXPECT_TRUE(Slurp(Latest(a)) == a_latest);
  EXPECT_EQ(Slurp(a / "config.toml"), smaller) << "a refused resume rewrote config.toml";
}

TEST(ReliabilityRunDirTest, ResumeChecksProgressCsvBeforeAppending) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::string err;
  ASSERT_EQ(RunCli(SmallRun(run, 2048), tmp / "first", &err), 0) << err;
  const std::string csv = Slurp(run / "progress.csv");
  std::vector<std::string> lines;
  {
    std::stringstream ss(csv);
    for (std::string l; std::getline(ss, l);) lines.push_back(l);
  }
  ASSERT_EQ(lines.size(), 9u);
  const auto join = [](const std::vector<std::string>& ls) {
    std::string s;
    for (const std::string& l : ls) s += l + "\n";
    return s;
  };
  const auto resume = [&](const std::string& name) {
    return RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / name, &err);
  };
  // Rows 2 and 3 swapped.
  std::vector<std::string> swapped = lines;
  std::swap(swapped[2], swapped[3]);
  WriteFile(run / "progress.csv", join(swapped));
  EXPECT_EQ(resume("swapped"), 2);
  EXPECT_TRUE(Has(err, (run / "progress.csv").string() + " line 3: time/iterations is '3', expected 2 (rows out of "
                       "order or missing)")) << err;
  EXPECT_EQ(Slurp(run / "progress.csv"), join(swapped)) << "a refused resume rewrote progress.csv";
  // Another header.
  const std::string first = lines[0].substr(0, lines[0].find(','));
  std::vector<std::string> header = lines;
  header[0].insert(first.size(), "X");
  WriteFile(run / "progress.csv", join(header));
  EXPECT_EQ(resume("header"), 2);
  EXPECT_TRUE(Has(err, "line 1: the header is not this run's: column 1 is '" + first + "X', expected '" + first +
                       "'")) << err;
  // A garbled cell.
  std::vector<std::string> garbled = lines;
  garbled[5].replace(0, 1, "x");
  WriteFile(run / "progress.csv", join(garbled));
  EXPECT_EQ(resume("garbled"), 2);
  EXPECT_TRUE(Has(err, "line 6: " + first + " is 'x")) << err;

  // Resumed from update 6: rows 7 and 8, and a row a kill cut short, go; the resumed run writes them again.
  fs::copy_file(run / "checkpoints" / "update_000006.safetensors", Latest(run), fs::copy_options::overwrite_existing);
  WriteFile(run / "progress.csv", join(lines) + lines[8].substr(0, 20));
  EXPECT_EQ(resume("ok"), 0) << err;
  EXPECT_EQ(ProgressIterations(run), OneTo(8));
}

TEST(ReliabilityRunDirTest, SummaryTimesAreCumulativeOverAStopAndResumes) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::string err;
  Child c(SmallRun(run, kStopResumeSteps), tmp / "first");
  ASSERT_TRUE(WaitForRows(run, 8, c)) << c.err();
  c.Signal(SIGINT);
  ASSERT_EQ(c.Wait(), 130) << c.err();
  const double stopped_seconds = ppo::ReadCheckpointProgress(Latest(run).string()).train_seconds;
  EXPECT_GT(stopped_seconds, 0);
  ASSERT_EQ(RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / "resume", &err), 0) << err;
  const auto [total, rate] = SummaryTimes(run);
  EXPECT_GT(total, stopped_seconds);
  EXPECT_NEAR(rate, kStopResumeSteps / total, 0.01 * rate);  // the summary rounds the time to 0.01 s
  // The resume of a finished run trains nothing: the times stay the run's, not 0 s and a huge rate.
  ASSERT_EQ(RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / "again", &err), 0) << err;
  const auto [again_total, again_rate] = SummaryTimes(run);
  EXPECT_EQ(again_total, total);
  EXPECT_EQ(again_rate, rate);
}

TEST(ReliabilityRunDirTest, ResumeRefusesFlagsThatWouldChangeTheRunAndEmptyPaths) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::string err;
  ASSERT_EQ(RunCli(SmallRun(run, 512), tmp / "first", &err), 0) << err;
  const std::string latest = Slurp(Latest(run));
  const std::string r = "--resume " + run.string() + ": ";
  const std::string fixed = " cannot be used with --resume (a resumed run keeps the config in its config.toml but "
                            "for run.total_timesteps; start a new run to change it)";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--seed", "3"}, r + "--seed 3" + fixed},
      {{"--set", "ppo.lr=0.001"}, r + "--set ppo.lr=0.001" + fixed},
      {{"--set", "run.total_timesteps=1024", "--set", "run.seed=4"}, r + "--set run.seed=4" + fixed},
      {{"--preset", "phase2"}, r + "--preset phase2" + fixed},
      {{"--config", (run / "config.toml").string()}, r + "--config " + (run / "config.toml").string() + fixed},
      {{"--out", (tmp / "elsewhere").string()},
       r + "--out " + (tmp / "elsewhere").string() + " cannot be used with --resume (the run continues in its own "
           "directory)"},
      {{"--force"}, r + "--force cannot be used with --resume (it replaces a run; --resume continues one)"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> args = {"train", "--resume", run.string(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    EXPECT_EQ(RunCli(args, tmp / "flag", &err), 2) << extra[0];
    EXPECT_TRUE(Has(err, message)) << err;
  }
  EXPECT_TRUE(Slurp(Latest(run)) == latest);
  // --threads does not change results: it applies.
  EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet", "--threads", "1"}, tmp / "threads", &err), 0) << err;
  // A larger budget trains on from the checkpoint, and config.toml keeps it.
  EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet", "--set", "run.total_timesteps=1024"}, tmp / "more",
                   &err),
            0)
      << err;
  EXPECT_EQ(ProgressIterations(run), OneTo(4));
  EXPECT_EQ(LoadedUpdate(Latest(run)), 4);
  EXPECT_TRUE(Has(Slurp(run / "config.toml"), "total_timesteps = 1024\n"));

  EXPECT_EQ(RunCli({"train", "--resume", "", "--print-config"}, tmp / "empty", &err), 2);
  EXPECT_TRUE(Has(err, "--resume needs the run directory to continue (got '')")) << err;
  EXPECT_EQ(RunCli({"train", "--preset", "", "--print-config"}, tmp / "preset", &err), 2);
  EXPECT_TRUE(Has(err, "--preset must name a preset: one of ")) << err;
  EXPECT_TRUE(Has(err, "(got '')")) << err;
  EXPECT_EQ(RunCli({"train", "--out", "", "--print-config"}, tmp / "out", &err), 2);
  EXPECT_TRUE(Has(err, "--out needs a directory (got '')")) << err;
}

// The plain (no terminal) progress lines of a run, in order.
std::vector<std::string> ProgressLines(const std::string& err, const std::string& label) {
  std::vector<std::string> out;
  std::stringstream ss(err);
  for (std::string l; std::getline(ss, l);) {
    if (l.rfind(label + ": ", 0) == 0) out.push_back(l);
  }
  return out;
}

TEST(ReliabilityRunDirTest, ProgressLinesAfterAStopAndAResume) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::vector<std::string> args = SmallRun(run, kStopResumeSteps);
  args.erase(std::find(args.begin(), args.end(), "--quiet"));
  Child c(args, tmp / "first");
  ASSERT_TRUE(WaitForRows(run, 8, c)) << c.err();
  c.Signal(SIGINT);
  ASSERT_EQ(c.Wait(), 130) << c.err();
  const std::vector<std::string> stopped = ProgressLines(c.err(), "phase1");
  ASSERT_FALSE(stopped.empty()) << c.err();
  EXPECT_FALSE(Has(stopped.back(), "100%")) << stopped.back();
  EXPECT_TRUE(Has(stopped.back(), "ETA stopped")) << stopped.back();

  Child resumed({"train", "--resume", run.string()}, tmp / "resumed");
  ASSERT_EQ(resumed.Wait(), 0) << resumed.err();
  const std::vector<std::string> lines = ProgressLines(resumed.err(), "phase1");
  ASSERT_GE(lines.size(), 2u) << resumed.err();
  // The resumed bar starts where the checkpoint was (8 of the run's updates at least), and its last line is printed
  // once.
  EXPECT_GE(std::atoi(lines.front().c_str() + 8), 8 * 100 * 256 / kStopResumeSteps) << lines.front();
  EXPECT_TRUE(Has(lines.back(), "100%")) << lines.back();
  EXPECT_FALSE(Has(lines[lines.size() - 2], "100%")) << resumed.err();
}

TEST(ReliabilityRunDirTest, InterruptedReproduceExits130AndTheSameCommandResumesIt) {
  TempDir tmp;
  const fs::path out = tmp / "rep";
  const std::vector<std::string> args = {
      "reproduce", "--phases", "phase1", "--seeds", "2", "--jobs", "1", "--episodes", "20", "--out", out.string(),
      "--set", "ppo.n_steps=256", "--set", "run.total_timesteps=8192", "--set", "run.checkpoint_every=1", "--quiet"};
  const fs::path seed1 = out / "phase1" / "seed1", seed2 = out / "phase1" / "seed2";
  {
    Child c(args, tmp / "first");
    ASSERT_TRUE(WaitForRows(seed2, 2, c)) << c.err();
    c.Signal(SIGINT);
    EXPECT_EQ(c.Wait(), 130) << c.err();
    EXPECT_TRUE(Has(c.err(), "reproduce stopped by signal 2: 1 of 2 runs complete")) << c.err();
    EXPECT_TRUE(Has(c.err(), "Resume with the same command")) << c.err();
  }
  EXPECT_FALSE(fs::exists(out / "results.md"));
  EXPECT_FALSE(fs::exists(out / "results.json"));
  const std::string seed1_latest = Slurp(Latest(seed1));
  const int64_t seed2_stop = LoadedUpdate(Latest(seed2));
  EXPECT_LT(seed2_stop, 32);
  std::string err;
  ASSERT_EQ(RunCli(args, tmp / "second", &err), 0) << err;
  EXPECT_TRUE(Slurp(Latest(seed1)) == seed1_latest) << "the complete run was trained again";
  EXPECT_EQ(ProgressIterations(seed2), OneTo(32));
  const std::string results = Slurp(out / "results.md");
  EXPECT_TRUE(Has(results, "(1 runs complete from an earlier reproduce, 1 resumed")) << results;
  // Everything complete: a third run trains nothing and gives the same table rows.
  const std::string seed2_latest = Slurp(Latest(seed2));
  ASSERT_EQ(RunCli(args, tmp / "third", &err), 0) << err;
  EXPECT_TRUE(Slurp(Latest(seed2)) == seed2_latest);
  const std::string again = Slurp(out / "results.md");
  EXPECT_EQ(again.substr(again.find("| phase1 |")), results.substr(results.find("| phase1 |")));
}

}  // namespace
}  // namespace gridppo::reliability_test
