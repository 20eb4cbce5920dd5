// Reliability: the real `gridppo` (GRIDPPO_CLI) killed, interrupted, starved of disk and fed NaNs, and the three file
// parsers (traces, configs, checkpoints) fed malformed input. Each run goes into its own mkdtemp directory.
//
// The SIGKILL moments come from a fixed-seed generator scaled by the measured length of an uninterrupted run, so
// the test is reproducible in intent though not in the exact instruction a kill lands on — which is the point.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "engine/trace.h"
#include "nn/safetensors.h"
#include "ppo/checkpoint.h"
#include "ppo/config.h"
#include "ppo/learner.h"

extern char** environ;

namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// A fresh directory, removed when the test ends.
class TempDir {
 public:
  TempDir() {
    std::string t = testing::TempDir() + "gridppo-rel-XXXXXX";
    if (::mkdtemp(t.data()) == nullptr) ADD_FAILURE() << "mkdtemp failed";
    path_ = t;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  operator const fs::path&() const { return path_; }  // NOLINT: reads as a path
  fs::path operator/(const std::string& s) const { return path_ / s; }

 private:
  fs::path path_;
};

struct SpawnOptions {
  std::vector<std::string> env;           // extra NAME=value entries
  std::optional<rlim_t> file_size_limit;  // RLIMIT_FSIZE, with SIGXFSZ ignored so writes fail with EFBIG
};

// One `gridppo` child; stdout/stderr go to files beside `log_prefix`.
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& log_prefix, const SpawnOptions& o = {})
      : out_(log_prefix.string() + ".out"), err_(log_prefix.string() + ".err") {
    std::vector<std::string> argv_s = {GRIDPPO_CLI};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_s;
    for (char** e = environ; *e != nullptr; ++e) env_s.emplace_back(*e);
    env_s.insert(env_s.end(), o.env.begin(), o.env.end());
    std::vector<char*> envp;
    for (auto& e : env_s) envp.push_back(e.data());
    envp.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {  // only async-signal-safe calls until exec
      const int fo = ::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int fe = ::open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fo, 1);
      ::dup2(fe, 2);
      ::signal(SIGINT, SIG_DFL);
      ::signal(SIGTERM, SIG_DFL);
      if (o.file_size_limit) {
        ::signal(SIGXFSZ, SIG_IGN);
        const rlimit lim{*o.file_size_limit, *o.file_size_limit};
        ::setrlimit(RLIMIT_FSIZE, &lim);
      }
      ::execve(argv[0], argv.data(), envp.data());
      ::_exit(127);
    }
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      Wait();
    }
  }
  pid_t pid() const { return pid_; }
  // True once the child has exited (reaps it).
  bool Exited() {
    if (reaped_) return true;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      reaped_ = true;
      status_ = status;
    }
    return reaped_;
  }
  void Signal(int sig) { ::kill(pid_, sig); }
  // Exit code, or 128 + signal when killed by a signal.
  int Wait() {
    if (!reaped_) {
      int status = 0;
      ::waitpid(pid_, &status, 0);
      reaped_ = true;
      status_ = status;
    }
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_);
  }
  bool KilledBySignal() const { return reaped_ && WIFSIGNALED(status_); }
  std::string out() const { return Slurp(out_); }
  std::string err() const { return Slurp(err_); }

 private:
  std::string out_, err_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

int RunCli(const std::vector<std::string>& args, const fs::path& log_prefix, std::string* err = nullptr,
        const SpawnOptions& o = {}) {
  Child c(args, log_prefix, o);
  const int code = c.Wait();
  if (err != nullptr) *err = c.err();
  return code;
}

// The small phase 1 run of the acceptance criteria: 32 updates of 256 steps, a checkpoint after each.
std::vector<std::string> SmallRun(const fs::path& dir, int64_t total = 8192) {
  return {"train",        "--preset", "phase1",
          "--set",        "ppo.n_steps=256",
          "--set",        "run.total_timesteps=" + std::to_string(total),
          "--set",        "run.checkpoint_every=1",
          "--set",        "run.eval_episodes=50",
          "--quiet",      "--out",    dir.string()};
}

fs::path Latest(const fs::path& run) { return run / "checkpoints" / "latest.safetensors"; }

// The checkpoint loaded in-process into a learner built from its own config; returns its update counter.
int64_t LoadedUpdate(const fs::path& checkpoint, bool* params_finite = nullptr) {
  gridppo::ppo::Learner learner(gridppo::ppo::CheckpointConfig(checkpoint.string()));
  gridppo::ppo::LoadCheckpoint(checkpoint.string(), learner);
  if (params_finite != nullptr) {
    *params_finite = true;
    for (float p : learner.net().params()) *params_finite = *params_finite && std::isfinite(p);
  }
  return learner.update();
}

// `gridppo eval DIR --episodes 10 --json` succeeds on the run's latest checkpoint.
void ExpectEvalLoads(const fs::path& run, const fs::path& logs) {
  std::string err;
  EXPECT_EQ(RunCli({"eval", run.string(), "--episodes", "10", "--json", "--quiet"}, logs / "eval", &err), 0) << err;
}

// The time/iterations column of progress.csv, row by row.
std::vector<int64_t> ProgressIterations(const fs::path& run) {
  std::ifstream in(run / "progress.csv");
  std::string header, row;
  std::getline(in, header);
  std::vector<std::string> cols;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
  const size_t col = std::find(cols.begin(), cols.end(), "time/iterations") - cols.begin();
  std::vector<int64_t> its;
  while (std::getline(in, row)) {
    std::stringstream rs(row);
    std::string cell;
    for (size_t i = 0; i <= col && std::getline(rs, cell, ','); ++i) {
    }
    its.push_back(std::strtoll(cell.c_str(), nullptr, 10));
  }
  return its;
}

std::vector<int64_t> OneTo(int64_t n) {
  std::vector<int64_t> v;
  for (int64_t i = 1; i <= n; ++i) v.push_back(i);
  return v;
}

bool WaitForRows(const fs::path& run, size_t rows, Child& c, std::chrono::seconds timeout = 120s) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (c.Exited()) return false;
    if (ProgressIterations(run).size() >= rows) return true;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

// ---------------------------------------------------------------------------------------------------------------
// SIGKILL at pseudo-random moments, then resume: the final checkpoint equals an uninterrupted run's byte for byte.

// The Release stage lands 20 kills. Under ASan+UBSan every run is several times slower, so that stage lands 6: the
// same code paths checked for memory errors, without the one test taking four minutes of the suite.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kKills = 6;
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
  const std::string ref_latest = Slurp(Latest(ref));
  const std::string ref_best = Slurp(ref / "checkpoints" / "best.safetensors");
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
      Child c(args, tmp / "child");
      if (kills_in_chain < 3) {
        // A moment within the uninterrupted run's length; a resumed run is shorter, so some kills come too late.
        const auto delay = std::chrono::duration<double>(moment(rng) * ref_seconds);
        const auto until = std::chrono::steady_clock::now() + delay;
        while (std::chrono::steady_clock::now() < until && !c.Exited()) std::this_thread::sleep_for(1ms);
        if (!c.Exited()) {
          c.Signal(SIGKILL);
          c.Wait();
          ASSERT_TRUE(c.KilledBySignal());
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
    EXPECT_TRUE(Slurp(Latest(run)) == ref_latest) << run << ": final checkpoint differs from the uninterrupted run";
    EXPECT_TRUE(Slurp(run / "checkpoints" / "best.safetensors") == ref_best) << run << ": best checkpoint differs";
    // Resume cut progress.csv back to each checkpoint, so every update has exactly one row.
    EXPECT_EQ(ProgressIterations(run), OneTo(32)) << run;
    for (const auto& e : fs::directory_iterator(run / "checkpoints")) {
      EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << "stale temp file " << e.path();
    }
  }
  std::printf("[ kills ] %d SIGKILLs landed over %d chains (%d before any checkpoint); reference run %.2f s\n", landed,
              chains, no_checkpoint_restarts, ref_seconds);
}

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
  TempDir tmp;
  const fs::path run = tmp / "run";
  // Long updates (16384 steps each) so that the second SIGINT arrives mid-update.
  std::vector<std::string> args = SmallRun(run, 10'000'000);
  args.insert(args.end(), {"--set", "ppo.n_steps=16384", "--set", "ppo.batch_size=4096"});
  Child c(args, tmp / "child");
  ASSERT_TRUE(WaitForRows(run, 1, c)) << c.err();
  // Wait for the first update's checkpoint to be in place.
  while (!fs::exists(Latest(run)) && !c.Exited()) std::this_thread::sleep_for(5ms);
  const std::string before = Slurp(Latest(run));
  c.Signal(SIGINT);
  std::this_thread::sleep_for(50ms);  // two signals sent back to back could merge into one
  const auto t = std::chrono::steady_clock::now();
  c.Signal(SIGINT);
  EXPECT_EQ(c.Wait(), 130);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  EXPECT_LT(seconds, 1.0);
  EXPECT_NE(c.err().find("second interrupt, exiting now"), std::string::npos) << c.err();
  // Whatever instant the exit came at, latest.safetensors is one whole checkpoint: the old one or a new one.
  bool finite = false;
  EXPECT_GE(LoadedUpdate(Latest(run), &finite), 1);
  EXPECT_TRUE(finite);
  ExpectEvalLoads(run, tmp);
  (void)before;
}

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

// ---------------------------------------------------------------------------------------------------------------
// Numerical guards (the poisoned-weight and rollback cases run in-process through the trainer's test seam:
// tests/ppo/trainer_test.cc).

TEST(ReliabilityNonFiniteTest, TrulyDivergingLearningRateStopsAtTheFirstUpdate) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::vector<std::string> args = SmallRun(run);
  args.insert(args.end(), {"--set", "ppo.lr=1e20"});
  std::string err;
  EXPECT_EQ(RunCli(args, tmp / "div", &err), 2);
  EXPECT_EQ(err.rfind("gridppo: error: update 1: train/loss is ", 0), 0u) << err;
  EXPECT_NE(err.find("nan (non-finite); training stopped and no checkpoint had been written yet\n"), std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(Latest(run)));
}

// ---------------------------------------------------------------------------------------------------------------
// Bad files: typed errors with clear messages, never a crash.

template <typename E, typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "(no error)";
}

std::string TraceError(const std::string& line) {
  return ErrorOf<gridppo::engine::TraceError>([&] { (void)gridppo::engine::ParseTraceLine(line, 7); });
}

TEST(ReliabilityBadFileTest, TraceParserRejectsMalformedLines) {
  const std::string good = R"({"id":"t","walls":[[2,3]],"actions":[2,2,1]})";
  ASSERT_NO_THROW(gridppo::engine::ParseTraceLine(good, 1));
  for (size_t n : {size_t{1}, size_t{10}, good.size() - 1}) {
    EXPECT_EQ(TraceError(good.substr(0, n)).rfind("line 7: malformed JSON: ", 0), 0u) << n;
  }
  EXPECT_EQ(TraceError("{\"id\":\"\xff\xfe\",\"walls\":[],\"actions\":[]}").rfind("line 7: malformed JSON: ", 0), 0u);
  EXPECT_EQ(TraceError(std::string(100000, '[')), "line 7: malformed JSON: nested deeper than 32 levels");
  // Deep but well-formed: parses without recursion, but printing it (error message, "seeds") would recurse.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_EQ(TraceError(R"({"id":"t","walls":[)" + deep + R"(],"actions":[]})"),
            "line 7: malformed JSON: nested deeper than 32 levels");
  EXPECT_EQ(TraceError(R"({"id":"t","walls":[],"actions":[],"seeds":)" + deep + "}"),
            "line 7: malformed JSON: nested deeper than 32 levels");
  EXPECT_EQ(TraceError(R"({"id":"t","walls":[[99999999999999999999,1]],"actions":[]})"),
            "line 7: walls[0] = [1e+20,1] must be a pair of integers [x, y]");
  EXPECT_EQ(TraceError(R"({"id":"t","walls":[],"actions":[7]})"), "line 7: actions[0] = 7 is outside 0..6");
  EXPECT_EQ(TraceError(R"({"id":"t","walls":[],"actions":[],"steps":[{"obs":[1]}]})"),
            "line 7: steps[0].obs must be an array of 147 integers");
  // A brace inside a string does not count as nesting.
  EXPECT_NO_THROW(gridppo::engine::ParseTraceLine(
      R"({"id":")" + std::string(100, '[') + R"(\"","walls":[],"actions":[]})", 1));
}

std::string ConfigError(const std::string& toml) {
  gridppo::ppo::Config cfg;
  try {
    gridppo::ppo::ApplyToml(cfg, toml, "bad.toml");
    gridppo::ppo::Validate(cfg);
  } catch (const gridppo::ppo::ConfigError& e) {
    return e.what();
  } catch (const gridppo::ppo::ConfigFileError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ReliabilityBadFileTest, ConfigParserRejectsMalformedText) {
  EXPECT_EQ(ConfigError("[ppo]\nlr = 3e-4\n"), "(no error)");
  EXPECT_NE(ConfigError("[ppo]\nlr = 3e-").find("bad.toml"), std::string::npos);
  EXPECT_NE(ConfigError("[ppo]\nlr = 3e-").find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("[pp").find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("[run]\nname = \"\xff\xfe\"\n").find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("\xc3\x28 = 1\n").find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("a = " + std::string(100000, '[')).find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("a = " + std::string(100000, '{')).find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError(std::string(100000, '[')).find("TOML syntax error"), std::string::npos);
  EXPECT_NE(ConfigError("[run]\ntotal_timesteps = 99999999999999999999999\n").find("bad.toml"), std::string::npos);
  EXPECT_NE(ConfigError("[run]\ntotal_timesteps = -1\n").find("run.total_timesteps"), std::string::npos);
  EXPECT_EQ(ConfigError(std::string("[env]\nsize = 10\0\n", 14)).find("(no error)"), std::string::npos);
}

class CheckpointFiles : public testing::Test {
 protected:
  void SetUp() override {
    cfg_ = gridppo::ppo::LoadConfig("phase1", std::nullopt,
                                    {"env.view_size=3", "env.n_envs=2", "ppo.n_steps=8", "ppo.batch_size=16",
                                     "policy.pi=[4]", "policy.vf=[4]", "run.total_timesteps=16", "run.threads=1"});
    gridppo::ppo::Learner learner(cfg_);
    learner.RunUpdate();
    good_ = (tmp_ / "good.safetensors").string();
    gridppo::ppo::SaveCheckpoint(good_, learner);
    bytes_ = Slurp(good_);
  }
  // The loader's answer for these bytes: the error message, or "(loaded)".
  std::string Load(const std::string& bytes) {
    const std::string path = (tmp_ / "bad.safetensors").string();
    WriteFile(path, bytes);
    try {
      gridppo::ppo::Learner learner(cfg_);
      gridppo::ppo::LoadCheckpoint(path, learner);
    } catch (const gridppo::nn::CheckpointError& e) {
      std::string m = e.what();
      return m.rfind(path + ": ", 0) == 0 ? m.substr(path.size() + 2) : "(no path) " + m;
    }
    return "(loaded)";
  }
  // The file rewritten with one tensor replaced (CRC and offsets recomputed).
  std::string Rewritten(const std::string& name, gridppo::nn::DType dtype, std::vector<int64_t> shape) {
    const auto f = gridppo::nn::SafetensorsFile::Parse(std::vector<unsigned char>(bytes_.begin(), bytes_.end()), "x");
    std::vector<std::vector<unsigned char>> keep;
    std::vector<gridppo::nn::TensorToWrite> t;
    for (const auto& [n, e] : f.entries()) {
      size_t size = e.end - e.begin;
      gridppo::nn::TensorToWrite w{n, e.dtype, e.shape, nullptr};
      if (n == name) {
        w.dtype = dtype;
        w.shape = shape;
        size = gridppo::nn::SizeOf(dtype);
        for (int64_t d : shape) size *= static_cast<size_t>(d);
      }
      keep.emplace_back(size, 0);
      t.push_back(w);
    }
    // Data pointers are taken after `keep` stops growing.
    size_t i = 0;
    for (const auto& [n, e] : f.entries()) {
      // Empty tensors have no storage: memcpy's pointers must not be null even for 0 bytes.
      if (n != name && e.end > e.begin) {
        std::memcpy(keep[i].data(), bytes_.data() + 8 + HeaderLen() + e.begin, e.end - e.begin);
      }
      t[i].data = keep[i].data();
      ++i;
    }
    std::map<std::string, std::string> meta = f.metadata();
    meta.erase("crc32");
    meta.erase("format");
    const std::string path = (tmp_ / "rewritten.safetensors").string();
    gridppo::nn::WriteSafetensors(path, t, meta);
    return Slurp(path);
  }
  uint64_t HeaderLen() const {
    uint64_t n = 0;
    std::memcpy(&n, bytes_.data(), 8);
    return n;
  }
  std::string WithHeader(const std::string& header, const std::string& payload = "") {
    std::string out(8, '\0');
    const uint64_t n = header.size();
    std::memcpy(out.data(), &n, 8);
    return out + header + payload;
  }

  TempDir tmp_;
  gridppo::ppo::Config cfg_;
  std::string good_, bytes_;
};

TEST_F(CheckpointFiles, GoodFileLoads) { EXPECT_EQ(Load(bytes_), "(loaded)"); }

TEST_F(CheckpointFiles, TruncatedFilesAreRejected) {
  EXPECT_EQ(Load(""), "truncated: 0 bytes, less than the 8-byte header length");
  EXPECT_EQ(Load(bytes_.substr(0, 5)), "truncated: 5 bytes, less than the 8-byte header length");
  EXPECT_EQ(Load(bytes_.substr(0, 100)),
            "truncated: header length " + std::to_string(HeaderLen()) + " but only 92 bytes follow");
  for (size_t n : {size_t{8} + HeaderLen() / 2, 8 + HeaderLen(), 8 + HeaderLen() + 1, bytes_.size() - 1}) {
    const std::string m = Load(bytes_.substr(0, n));
    if (n < 8 + HeaderLen()) {
      EXPECT_EQ(m, "truncated: header length " + std::to_string(HeaderLen()) + " but only " + std::to_string(n - 8) +
                       " bytes follow");
      continue;
    }
    EXPECT_NE(m.find("outside the " + std::to_string(n - 8 - HeaderLen()) + "-byte payload"), std::string::npos)
        << n << ": " << m;
  }
}

TEST_F(CheckpointFiles, WrongMagicAndHugeDeclaredSizesAreRejected) {
  std::string b = bytes_;
  const uint64_t huge = ~uint64_t{0};
  std::memcpy(b.data(), &huge, 8);
  EXPECT_EQ(Load(b), "header length 18446744073709551615 exceeds the 100000000-byte limit");
  EXPECT_EQ(Load("PK\x03\x04garbage-zip-file"), "header length 7093839458138803024 exceeds the 100000000-byte limit");
  EXPECT_EQ(Load(WithHeader("not json")), "header is not valid JSON");
  EXPECT_EQ(Load(WithHeader("[1,2]")), "header is not a JSON object");
  EXPECT_EQ(Load(WithHeader(R"({"a":{"dtype":"F32","shape":[4611686018427387904,8],"data_offsets":[0,0]}})")),
            "tensor 'a' declares a size that overflows 64 bits");
  EXPECT_EQ(Load(WithHeader(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,18446744073709551615]}})")),
            "tensor 'a' has data_offsets [0, 18446744073709551615) outside the 0-byte payload");
  EXPECT_EQ(Load(WithHeader(R"({"a":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", "abcd")),
            "tensor 'a' has a shape entry that is not a non-negative integer");
  // Not a gridppo checkpoint: the format marker is the magic number.
  EXPECT_EQ(Load(WithHeader(R"({"__metadata__":{"crc32":"00000000"}})")),
            "not a gridppo learner checkpoint (metadata 'gridppo' is missing, expected 'gridppo-checkpoint-1')");
  std::string other = bytes_;
  const size_t at = other.find("gridppo-checkpoint-1");
  ASSERT_NE(at, std::string::npos);
  other[at + 19] = '9';
  EXPECT_EQ(Load(other), "not a gridppo learner checkpoint (metadata 'gridppo' is 'gridppo-checkpoint-9', expected "
                         "'gridppo-checkpoint-1')");
}

TEST_F(CheckpointFiles, WrongShapesAndDtypesAreRejected) {
  EXPECT_EQ(Load(Rewritten("action_net.weight", gridppo::nn::DType::kF32, {5, 4})),
            "tensor 'action_net.weight' has shape [5, 4] but [7, 4] was expected");
  EXPECT_EQ(Load(Rewritten("action_net.weight", gridppo::nn::DType::kF64, {7, 4})),
            "tensor 'action_net.weight' has dtype F64 but F32 was expected");
  EXPECT_EQ(Load(Rewritten("vecnorm.obs_mean", gridppo::nn::DType::kF64, {26})),
            "tensor 'vecnorm.obs_mean' has shape [26] but [27] was expected");
  EXPECT_EQ(Load(Rewritten("learner.counters", gridppo::nn::DType::kI32, {3})),
            "tensor 'learner.counters' has dtype I32 but I64 was expected");
  EXPECT_EQ(Load(Rewritten("episodes.lengths", gridppo::nn::DType::kI32, {1000})),
            "episodes.returns and episodes.lengths disagree in size");
  // A dtype name in the header that disagrees with the byte count.
  std::string b = bytes_;
  const size_t at = b.find(R"("dtype":"F32")");
  ASSERT_NE(at, std::string::npos);
  b.replace(at, 13, R"("dtype":"F64")");
  const std::string m = Load(b);
  EXPECT_NE(m.find("and dtype F64 ("), std::string::npos) << m;
  EXPECT_NE(m.find("bytes) but data_offsets span"), std::string::npos) << m;
}

TEST_F(CheckpointFiles, WrongCrcIsRejected) {
  std::string b = bytes_;
  b[b.size() - 3] ^= 0x40;
  const std::string m = Load(b);
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  GTEST_SKIP() << "CRC checks are off in fuzzing builds";
#endif
  EXPECT_EQ(m.rfind("payload CRC32 is ", 0), 0u) << m;
  EXPECT_NE(m.find(" (corrupted file)"), std::string::npos) << m;
}

TEST_F(CheckpointFiles, NonUtf8AndDeeplyNestedHeadersAreRejected) {
  EXPECT_EQ(Load(WithHeader("{\"\xff\xfe\":1}")), "header is not valid JSON");
  EXPECT_EQ(Load(WithHeader(std::string(100000, '['))), "header is not valid JSON");
  EXPECT_EQ(Load(WithHeader(std::string(100000, '[') + std::string(100000, ']'))), "header is not a JSON object");
  EXPECT_EQ(Load(WithHeader(R"({"__metadata__":{"x":)" + std::string(100000, '[') + std::string(100000, ']') + "}}")),
            "__metadata__.x is not a string");
  EXPECT_EQ(Load(WithHeader(R"({"a":)" + std::string(100000, '[') + std::string(100000, ']') + "}")),
            "tensor 'a' needs \"dtype\" (string), \"shape\" (array) and \"data_offsets\" ([begin, end])");
}

TEST_F(CheckpointFiles, BadConfigInsideTheCheckpointIsRejected) {
  std::string b = bytes_;
  const std::string key = "total_timesteps = 16";
  const size_t at = b.find(key);
  ASSERT_NE(at, std::string::npos);
  b[at + key.size() - 1] = 'x';  // "total_timesteps = 1x": same length, so the header stays the same size
  const std::string path = (tmp_ / "badcfg.safetensors").string();
  WriteFile(path, b);
  const std::string m = ErrorOf<gridppo::ppo::ConfigFileError>([&] { (void)gridppo::ppo::CheckpointConfig(path); });
  EXPECT_EQ(m.rfind(path + " (metadata 'config')", 0), 0u) << m;
  EXPECT_NE(m.find("TOML syntax error"), std::string::npos) << m;
}

// ---------------------------------------------------------------------------------------------------------------
// Inputs the fuzzers found (tests/fuzz/regressions/<target>/*): each must give a typed error or parse, not crash.

fs::path Regressions(const char* target) { return fs::path(__FILE__).parent_path().parent_path() / "fuzz" /
                                                  "regressions" / target; }

std::vector<fs::path> RegressionInputs(const char* target) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(Regressions(target), ec)) out.push_back(e.path());
  return out;
}

TEST(ReliabilityFuzzRegressionTest, TraceInputs) {
  for (const fs::path& p : RegressionInputs("trace")) {
    std::istringstream in(Slurp(p));
    try {
      for (const auto& t : gridppo::engine::ParseTraces(in)) (void)gridppo::engine::FormatTrace(t);
    } catch (const gridppo::engine::TraceError&) {
    }
  }
}

TEST(ReliabilityFuzzRegressionTest, ConfigInputs) {
  for (const fs::path& p : RegressionInputs("config")) (void)ConfigError(Slurp(p));
}

TEST_F(CheckpointFiles, FuzzRegressionInputs) {
  for (const fs::path& p : RegressionInputs("checkpoint")) (void)Load(Slurp(p));
}

}  // namespace
