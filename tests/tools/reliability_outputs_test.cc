// Reliability of what the CLI writes: stdout write errors exit non-zero; render's PNG and GIF and eval.json are
// replaced whole or not at all (a full disk, an interrupt: the previous file stays, no temp file is left); replay
// streams its output in memory that does not grow with the trace.
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reliability_support.h"

namespace gridppo::reliability_test {
namespace {

// Names in dir that look like the atomic writer's temp files.
std::vector<std::string> TempFiles(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) found.push_back(e.path().string());
  }
  return found;
}

// `gridppo ARGS > /dev/full`: the exit code and stderr.
int RunToDevFull(const std::string& args, const fs::path& err_file, std::string* err) {
  const std::string cmd = std::string("'") + GRIDPPO_CLI + "' " + args + " >/dev/full 2>'" + err_file.string() + "'";
  const int status = std::system(cmd.c_str());
  *err = Slurp(err_file);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ReliabilityOutputsTest, StdoutWriteErrorsExitNonZero) {
  TempDir tmp;
  const std::string golden = std::string(GRIDPPO_SHARED_DIR) + "/golden/public.jsonl";
  for (const std::string& args :
       {std::string("train --print-config"), std::string("--help"), std::string("train --help"),
        std::string("--version"), std::string("bench env --envs 64 --seconds 0.01 --repeats 1"),
        std::string("render --seed 1 --out '") + (tmp / "l.png").string() + "'", "replay '" + golden + "'"}) {
    std::string err;
    EXPECT_EQ(RunToDevFull(args, tmp / "err", &err), 2) << args;
    EXPECT_NE(err.find("gridppo: error: cannot write to standard output (No space left on device)\n"),
              std::string::npos)
        << args << ": " << err;
  }
}

TEST(ReliabilityOutputsTest, LayoutPngOnAFullDiskKeepsThePreviousFile) {
  TempDir tmp;
  const fs::path png = tmp / "layout.png";
  WriteFile(png, "the previous picture");
  SpawnOptions o;
  o.file_size_limit = 4096;  // a 2560 px PNG is far larger
  std::string err;
  EXPECT_EQ(RunCli({"render", "--seed", "1", "--tile-px", "256", "--out", png.string()}, tmp / "full", &err, o), 2);
  EXPECT_EQ(err, "gridppo: error: cannot write " + png.string() + ": write failed: File too large\n");
  EXPECT_EQ(Slurp(png), "the previous picture");
  EXPECT_EQ(TempFiles(tmp), std::vector<std::string>{});
  // With room, it is replaced whole.
  EXPECT_EQ(RunCli({"render", "--seed", "1", "--out", png.string()}, tmp / "ok", &err), 0) << err;
  EXPECT_EQ(Slurp(png).substr(1, 3), "PNG");
}

// A tiny trained run to animate and evaluate: 5x5 grid, one 64-step update.
class TinyRunOutputs : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir();
    run_ = new fs::path(tmp_->path() / "run");
    std::string err;
    ASSERT_EQ(RunCli({"train", "--preset", "phase1", "--set", "env.size=5", "--set", "ppo.n_steps=64", "--set",
                      "run.total_timesteps=64", "--set", "run.eval_episodes=10", "--quiet", "--out", run_->string()},
                     tmp_->path() / "train", &err),
              0)
        << err;
  }
  static void TearDownTestSuite() {
    delete run_;
    delete tmp_;
  }
  static TempDir* tmp_;
  static fs::path* run_;
};
TempDir* TinyRunOutputs::tmp_ = nullptr;
fs::path* TinyRunOutputs::run_ = nullptr;

TEST_F(TinyRunOutputs, GifOnAFullDiskKeepsThePreviousFile) {
  TempDir tmp;
  const fs::path gif = tmp / "episode.gif";
  WriteFile(gif, "the previous animation");
  SpawnOptions o;
  o.file_size_limit = 20000;  // a few frames
  std::string err;
  EXPECT_EQ(RunCli({"render", "--checkpoint", run_->string(), "--episodes", "20", "--tile-px", "64", "--out",
                    gif.string()},
                   tmp / "full", &err, o),
            2);
  EXPECT_EQ(err, "gridppo: error: cannot write " + gif.string() + ": write failed: File too large\n");
  EXPECT_EQ(Slurp(gif), "the previous animation");
  EXPECT_EQ(TempFiles(tmp), std::vector<std::string>{});
}

TEST_F(TinyRunOutputs, InterruptedGifKeepsThePreviousFile) {
  TempDir tmp;
  const fs::path gif = tmp / "episode.gif";
  WriteFile(gif, "the previous animation");
  // 100 episodes at 256 px per tile: many seconds of frames, so the signal lands mid-file.
  Child c({"render", "--checkpoint", run_->string(), "--episodes", "100", "--tile-px", "256", "--out", gif.string()},
          tmp / "render");
  const auto until = std::chrono::steady_clock::now() + 120s;
  while (TempFiles(tmp).empty() && !c.Exited() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_FALSE(TempFiles(tmp).empty()) << "the GIF's temp file never appeared: " << c.err();
  std::this_thread::sleep_for(200ms);  // some frames into it
  c.Signal(SIGINT);
  EXPECT_EQ(c.Wait(), 130) << c.err();
  EXPECT_NE(c.err().find("gridppo: render stopped by signal 2; " + gif.string() +
                         " was not written (a file there is unchanged)\n"),
            std::string::npos)
      << c.err();
  EXPECT_EQ(Slurp(gif), "the previous animation");
  EXPECT_EQ(TempFiles(tmp), std::vector<std::string>{});
}

TEST_F(TinyRunOutputs, EvalJsonIsReplacedWholeAndAFailedWriteExitsTwo) {
  const fs::path eval_json = *run_ / "eval.json";
  WriteFile(eval_json, "{\"previous\": true}\n");
  SpawnOptions o;
  // Between the compact JSON on stdout (about 690 bytes, also under the limit) and the indented eval.json (about 860).
  o.file_size_limit = 770;
  Child c({"eval", run_->string(), "--episodes", "10", "--json", "--quiet"}, tmp_->path() / "eval_full", o);
  EXPECT_EQ(c.Wait(), 2);
  EXPECT_EQ(c.err(), "gridppo: error: cannot write " + eval_json.string() + ": write failed: File too large\n");
  EXPECT_EQ(nlohmann::json::parse(c.out())["episodes"], 10);  // the result still reached stdout
  EXPECT_EQ(Slurp(eval_json), "{\"previous\": true}\n");
  EXPECT_EQ(TempFiles(*run_), std::vector<std::string>{});
  std::string err;
  EXPECT_EQ(RunCli({"eval", run_->string(), "--episodes", "10", "--quiet"}, tmp_->path() / "eval_ok", &err), 0) << err;
  EXPECT_EQ(nlohmann::json::parse(Slurp(eval_json))["episodes"], 10);
}

// The result is printed first, and eval.json replaced only once the print has reached stdout: a failed print leaves
// the file as it was.
TEST_F(TinyRunOutputs, EvalToAFullStdoutLeavesEvalJsonAsItWas) {
  const fs::path eval_json = *run_ / "eval.json";
  WriteFile(eval_json, "{\"previous\": true}\n");
  for (const std::string flags : {"", " --json"}) {
    std::string err;
    EXPECT_EQ(RunToDevFull("eval '" + run_->string() + "' --episodes 10 --quiet" + flags,
                           tmp_->path() / "eval_dev_full.err", &err),
              2)
        << flags;
    EXPECT_EQ(err, "gridppo: error: cannot write to standard output (No space left on device)\n") << flags;
    EXPECT_EQ(Slurp(eval_json), "{\"previous\": true}\n") << flags;
  }
  EXPECT_EQ(TempFiles(*run_), std::vector<std::string>{});
}

TEST_F(TinyRunOutputs, EvalSeedMustLeaveRoomForTheEvalSeedOffset) {
  // eval --seed S evaluates on S + run.eval_seed_offset: the config's own rule, not a signed overflow.
  std::string err;
  EXPECT_EQ(RunCli({"eval", run_->string(), "--seed", "9223372036854775807", "--episodes", "10", "--quiet"},
                   tmp_->path() / "eval_seed", &err),
            2);
  EXPECT_EQ(err, "gridppo: error: run.seed + run.eval_seed_offset must be <= 9223372036854775807 (got "
                 "9223372036854775807 and 4294967296)\n");
}

// A read-only directory: root writes through permission bits, so it takes a read-only bind mount (root only).
TEST_F(TinyRunOutputs, EvalIntoAReadOnlyRunDirectoryExitsTwo) {
  if (::geteuid() != 0) GTEST_SKIP() << "a read-only bind mount needs root";
  const fs::path ro = tmp_->path() / "ro";
  fs::create_directories(ro);
  fs::copy(*run_, ro, fs::copy_options::recursive);
  if (::mount(ro.c_str(), ro.c_str(), nullptr, MS_BIND, nullptr) != 0 ||
      ::mount(nullptr, ro.c_str(), nullptr, MS_BIND | MS_REMOUNT | MS_RDONLY, nullptr) != 0) {
    GTEST_SKIP() << "cannot make a read-only bind mount here: " << std::strerror(errno);
  }
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{ro};
  std::string err;
  EXPECT_EQ(RunCli({"eval", ro.string(), "--episodes", "10", "--quiet"}, tmp_->path() / "eval_ro", &err), 2);
  EXPECT_EQ(err, "gridppo: error: cannot write " + (ro / "eval.json").string() +
                     ": cannot create a temporary file: Read-only file system\n");
}

// `gridppo replay PATH > out`: exit code and the child's peak RSS in KiB (wait4).
int ReplayPeakRss(const fs::path& trace, const fs::path& out, long* max_rss_kib) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::string prog = GRIDPPO_CLI, sub = "replay", path = trace.string();
  char* argv[] = {prog.data(), sub.data(), path.data(), nullptr};
  // ASan keeps freed blocks in a quarantine (256 MB by default), which a streaming loop fills however little it holds
  // at once: a small one keeps the child's peak RSS its own. Without ASan the option is never read.
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "ASAN_OPTIONS=", 13) != 0) env.emplace_back(*e);
  }
  const char* asan = std::getenv("ASAN_OPTIONS");
  env.push_back(std::string("ASAN_OPTIONS=") + (asan != nullptr ? std::string(asan) + ":" : "") + "quarantine_size_mb=4");
  std::vector<char*> envp;
  for (std::string& v : env) envp.push_back(v.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, prog.c_str(), &actions, nullptr, argv, envp.data()) != 0) return -1;
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  *max_rss_kib = usage.ru_maxrss;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ReliabilityOutputsTest, ReplayStreamsALongTraceInBoundedMemory) {
  TempDir tmp;
  constexpr int kActions = 100000;
  std::string actions;
  for (int k = 0; k < kActions; ++k) actions += (k ? "," : "") + std::to_string((k * 5 + k / 7) % 7);
  WriteFile(tmp / "long.jsonl", R"({"id":"long","walls":[[3,3]],"actions":[)" + actions + "]}\n");
  long rss_kib = 0;
  ASSERT_EQ(ReplayPeakRss(tmp / "long.jsonl", tmp / "out.jsonl", &rss_kib), 0);
  // The whole document built in memory took about 650 MB for these 100k steps; streamed, one step and a 64 KiB
  // chunk: the process's baseline (tens of MB, more under ASan) and no more.
  EXPECT_LT(rss_kib, 150 * 1024) << "peak RSS " << rss_kib << " KiB";
  const std::string out = Slurp(tmp / "out.jsonl");
  EXPECT_EQ(out.rfind(R"({"id":"long","walls":[[3,3]],"actions":[0,5,3,1,)", 0), 0u);
  ASSERT_GT(out.size(), 4u);
  EXPECT_EQ(out.substr(out.size() - 4), "}]}\n");
  size_t steps = 0;
  for (size_t at = out.find("{\"obs\":"); at != std::string::npos; at = out.find("{\"obs\":", at + 1)) ++steps;
  EXPECT_EQ(steps, static_cast<size_t>(kActions) + 1);
}

}  // namespace
}  // namespace gridppo::reliability_test
