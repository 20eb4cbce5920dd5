// What the tests that start mpirun share: a fresh directory per test, the mpirun command line (as root in CI), and a
// job started in the background so that a test can kill one of its ranks.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "cli_runner.h"

namespace gridppo::testing_mpi {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// A fresh directory per test, removed at the end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(testing::TempDir() + "gridppo_mpi_" + std::to_string(getpid()) + "_" + name) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

inline std::string Mpirun(int ranks, const std::string& mpi_flags = "") {
  // CI runs as root, which Open MPI refuses unless both of these say otherwise (mpirun reads them).
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  return std::string(GRIDPPO_MPIEXEC) + " -np " + std::to_string(ranks) + " --oversubscribe " + mpi_flags + " " + GRIDPPO_CLI;
}

// mpirun started in the background, its output in files.
class Launch {
 public:
  Launch(const std::string& line, const fs::path& log) : log_(log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const std::string cmd = "exec " + line + " >'" + log.string() + ".out' 2>'" + log.string() + ".err'";
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~Launch() {
    if (pid_ > 0 && !reaped_) {
      ::kill(-pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  // The exit code, or -1 when it did not end within `limit` (then it is killed).
  int Wait(std::chrono::seconds limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > until) return -1;
      std::this_thread::sleep_for(20ms);
    }
    reaped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  std::string err() const { return testing_cli::Slurp(log_.string() + ".err"); }

 private:
  fs::path log_;
  pid_t pid_ = -1;
  bool reaped_ = false;
};

// The pid of MPI rank `rank` among the processes whose command line mentions `needle` (read from /proc), or 0.
inline int RankPid(const std::string& needle, int rank) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string cmdline = testing_cli::Slurp("/proc/" + name + "/cmdline");
    if (cmdline.find(needle) == std::string::npos) continue;
    const std::string env = testing_cli::Slurp("/proc/" + name + "/environ");
    if (env.find("OMPI_COMM_WORLD_RANK=" + std::to_string(rank) + '\0') != std::string::npos) return std::stoi(name);
  }
  return 0;
}

}  // namespace gridppo::testing_mpi
