// Reliability when stdout goes away: `gridppo train --verbose 1 | head -1` once head has exited. The program ignores
// SIGPIPE, so the failed write of the console table is an error like a full disk: the run stops at that update with
// its checkpoint written, exits 2 saying why on stderr, and resumes from there.
#include <string>

#include "reliability_support.h"

namespace gridppo::reliability_test {
namespace {

TEST(ReliabilityPipeTest, AClosedStdoutStopsTrainingCheckpointedWithExit2) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  std::vector<std::string> args = SmallRun(run);
  args.push_back("--verbose");
  args.push_back("1");
  SpawnOptions o;
  o.stdout_to_closed_pipe = true;
  Child c(args, tmp / "train", o);
  const int code = c.Wait();
  EXPECT_FALSE(c.KilledBySignal()) << "killed by signal " << code - 128 << " (SIGPIPE is 13)";
  EXPECT_EQ(code, 2) << c.err();
  EXPECT_NE(c.err().find("gridppo: error: cannot write to standard output (Broken pipe): training stopped after "
                         "update "),
            std::string::npos)
      << c.err();
  // Stopped early (the table fails at the first or second update of 32), with a checkpoint of where it stopped.
  const int64_t stopped = LoadedUpdateOr(Latest(run), -1);
  EXPECT_GE(stopped, 1);
  EXPECT_LT(stopped, 32);
  EXPECT_NE(c.err().find("update " + std::to_string(stopped) + ", checkpointed in " + Latest(run).string()),
            std::string::npos)
      << c.err();
  std::string err;
  EXPECT_EQ(RunCli({"train", "--resume", run.string(), "--quiet"}, tmp / "resume", &err), 0) << err;
  EXPECT_EQ(LoadedUpdate(Latest(run)), 32);
}

}  // namespace
}  // namespace gridppo::reliability_test
