// Runs the built `gridppo` (path from GRIDPPO_CLI) with arguments -> exit code, stdout and stderr. Each call gets
// its own capture files (pid + counter), so CLI tests in different processes may run side by side under ctest -j.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "temp_path.h"

namespace gridppo::testing_cli {

struct Result {
  int code;
  std::string out;
  std::string err;
};

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs a shell command line with stdout and stderr captured in log_base + ".out" / ".err" (left in place).
inline Result RunShell(const std::string& line, const std::string& log_base) {
  const std::string out = log_base + ".out", err = log_base + ".err";
  const int status = std::system((line + " >'" + out + "' 2>'" + err + "'").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out), Slurp(err)};
}

// The last line of a command's stdout, parsed: the JSON line `gridppo bench` ends with.
inline nlohmann::json LastJsonLine(const std::string& out) {
  const std::size_t end = out.find_last_not_of('\n');
  const std::size_t begin = end == std::string::npos ? 0 : out.rfind('\n', end);
  return nlohmann::json::parse(out.substr(begin == std::string::npos ? 0 : begin + 1));
}

inline Result RunCli(const std::string& args) {
  static std::atomic<int> counter{0};
  const std::string base = ::testing::TempDir() + "gridppo_cli_run_" + std::to_string(getpid()) + "_" +
                           std::to_string(counter++);
  Result r = RunShell(std::string("'") + GRIDPPO_CLI + "' " + args, base);
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

// One bad invocation and the exact message it must give: exit 2, the message on stderr, nothing on stdout.
struct Case {
  std::string args;
  std::string message;  // without "gridppo: error: " and the newline
};

inline void ExpectErrors(const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    const Result r = RunCli(c.args);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_EQ(r.err, "gridppo: error: " + c.message + "\n") << c.args;
    EXPECT_EQ(r.out, "") << c.args;
  }
}

}  // namespace gridppo::testing_cli
