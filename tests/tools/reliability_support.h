// Support for the reliability tests, one file per concern (kill, signals, disk, numerical guards, bad files):
// temp directories, the real `gridppo` child process (GRIDPPO_CLI) with its logs, the small phase 1 run, and
// readers of what a run leaves on disk.
#pragma once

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

namespace gridppo::reliability_test {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

inline std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void WriteFile(const fs::path& path, const std::string& bytes) {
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
  std::vector<std::string> env;              // extra NAME=value entries
  std::optional<rlim_t> file_size_limit;     // RLIMIT_FSIZE, with SIGXFSZ ignored so writes fail with EFBIG
  std::optional<rlim_t> address_space_limit;  // RLIMIT_AS, as `prlimit --as` sets it
  bool stdout_to_closed_pipe = false;        // stdout a pipe nobody reads (`| head -1` after head has exited)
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
    int pipe_fds[2] = {-1, -1};
    if (o.stdout_to_closed_pipe && ::pipe(pipe_fds) != 0) ADD_FAILURE() << "pipe failed";
    pid_ = ::fork();
    if (pid_ == 0) {  // only async-signal-safe calls until exec
      const int fo = o.stdout_to_closed_pipe ? pipe_fds[1] : ::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (o.stdout_to_closed_pipe) ::close(pipe_fds[0]);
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
      if (o.address_space_limit) {
        const rlimit lim{*o.address_space_limit, *o.address_space_limit};
        ::setrlimit(RLIMIT_AS, &lim);
      }
      // The child starts with SIGPIPE at its default (death), as from a shell: the program must change it itself.
      ::signal(SIGPIPE, SIG_DFL);
      ::execve(argv[0], argv.data(), envp.data());
      ::_exit(127);
    }
    if (o.stdout_to_closed_pipe) ::close(pipe_fds[0]), ::close(pipe_fds[1]);  // no reader is left anywhere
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

inline int RunCli(const std::vector<std::string>& args, const fs::path& log_prefix, std::string* err = nullptr,
        const SpawnOptions& o = {}) {
  Child c(args, log_prefix, o);
  const int code = c.Wait();
  if (err != nullptr) *err = c.err();
  return code;
}

// The small phase 1 run of the acceptance criteria: 32 updates of 256 steps, a checkpoint after each.
// The budget of the runs stopped after 8 of their updates and then resumed: 64 updates in Release, so the stop
// lands well before the end; 16 under ASan+UBSan, where each update is about 30 times slower and the 48 it spares
// cost half a minute per test.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr int64_t kStopResumeSteps = 4096;
#else
inline constexpr int64_t kStopResumeSteps = 16384;
#endif

inline std::vector<std::string> SmallRun(const fs::path& dir, int64_t total = 8192) {
  return {"train",        "--preset", "phase1",
          "--set",        "ppo.n_steps=256",
          "--set",        "run.total_timesteps=" + std::to_string(total),
          "--set",        "run.checkpoint_every=1",
          "--set",        "run.eval_episodes=50",
          "--quiet",      "--out",    dir.string()};
}

inline fs::path Latest(const fs::path& run) { return run / "checkpoints" / "latest.safetensors"; }

// The checkpoint loaded in-process into a learner built from its own config; returns its update counter.
inline int64_t LoadedUpdate(const fs::path& checkpoint, bool* params_finite = nullptr) {
  gridppo::ppo::Learner learner(gridppo::ppo::CheckpointConfig(checkpoint.string()));
  gridppo::ppo::LoadCheckpoint(checkpoint.string(), learner);
  if (params_finite != nullptr) {
    *params_finite = true;
    for (float p : learner.net().params()) *params_finite = *params_finite && std::isfinite(p);
  }
  return learner.update();
}

// The same, or `missing` while the file is absent or not yet a whole checkpoint (a run that is still writing it).
inline int64_t LoadedUpdateOr(const fs::path& checkpoint, int64_t missing) {
  try {
    return LoadedUpdate(checkpoint);
  } catch (const std::exception&) {
    return missing;
  }
}

// `gridppo eval DIR --episodes 10 --json` succeeds on the run's latest checkpoint.
inline void ExpectEvalLoads(const fs::path& run, const fs::path& logs) {
  std::string err;
  EXPECT_EQ(RunCli({"eval", run.string(), "--episodes", "10", "--json", "--quiet"}, logs / "eval", &err), 0) << err;
}

// The time/iterations column of progress.csv, row by row.
inline std::vector<int64_t> ProgressIterations(const fs::path& run) {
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

inline std::vector<int64_t> OneTo(int64_t n) {
  std::vector<int64_t> v;
  for (int64_t i = 1; i <= n; ++i) v.push_back(i);
  return v;
}

inline bool WaitForRows(const fs::path& run, size_t rows, Child& c, std::chrono::seconds timeout = 120s) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (c.Exited()) return false;
    if (ProgressIterations(run).size() >= rows) return true;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}


}  // namespace gridppo::reliability_test
