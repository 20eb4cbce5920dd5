// CLI parsing and its errors: the built `gridppo` (path from GRIDPPO_CLI) on bad subcommands, keys, types, ranges,
// files and output directories -> exit code 2 and the exact one-line message on stderr.
#include <gtest/gtest.h>

#include "cli_runner.h"
#include "ppo/communicator.h"
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace {
using gridppo::testing_cli::Result;
using gridppo::testing_cli::Case;
using gridppo::testing_cli::ExpectErrors;
using gridppo::testing_cli::RunCli;
using gridppo::testing_cli::Slurp;
namespace fs = std::filesystem;

constexpr const char* kValid = "(valid: train, eval, reproduce, ablate, tasks, replay, render, bench)";

TEST(CliErrors, UnknownSubcommandListsTheValidOnes) {
  ExpectErrors({
      {"frob", std::string("unknown subcommand 'frob' ") + kValid},
      {"trian --preset phase1", std::string("unknown subcommand 'trian' ") + kValid + " (did you mean 'train'?)"},
      {"evaluate", std::string("unknown subcommand 'evaluate' ") + kValid},
      {"", std::string("a subcommand is required ") + kValid},
  });
}

TEST(CliErrors, UnknownKeySuggestsTheClosest) {
  ExpectErrors({
      {"train --set ppo.lrr=3e-4 --print-config", "unknown key 'ppo.lrr' (did you mean 'ppo.lr'?)"},
      {"train --set env.n_env=16 --print-config", "unknown key 'env.n_env' (did you mean 'env.n_envs'?)"},
      {"train --set ppo.n_epochs --print-config", "--set expects key=value (got \"ppo.n_epochs\")"},
  });
}

TEST(CliErrors, BadTypeAndOutOfRangeNameTheKey) {
  ExpectErrors({
      {"train --set ppo.n_epochs=abc --print-config", "ppo.n_epochs must be an integer (got \"abc\")"},
      {"train --set env.wall_prob=1.5 --print-config", "env.wall_prob must be in [0, 1] (got 1.5)"},
      {"train --preset phase9 --print-config",
       "unknown preset 'phase9' (valid: crossing-ppo, doorkey-ppo, doorkey8-ppo, dynamic-obstacles-ppo, "
       "empty-ppo, empty8-ppo, fourrooms-ppo, gotodoor-ppo, keycorridor-ppo, lavagap-ppo, multiroom-ppo, phase1, "
       "phase1-vanilla, phase2, phase3, phase3-literal, phase3-published, phase4, phase4-literal, phase4-long, "
       "phase4-published, redbluedoors-ppo, unlock-ppo)"},
      {"render --seed 1 --tile-px 2", "--tile-px: must be an integer in [4, 256] (got 2)"},
      {"render --checkpoint x --episodes 0", "--episodes: must be an integer in [1, 100] (got 0)"},
      {"reproduce --seeds 0", "--seeds: must be an integer in [1, 1000] (got 0)"},
      {"reproduce --reading lteral", "--reading must be one of theory, literal, published, all (got \"lteral\")"},
      {"ablate --groups phase4-off",
       "--groups must be a list of theory-off, theory-on, literal-off, vanilla-on, literal-on (got \"phase4-off\")"},
  });
}

TEST(CliErrors, ANumberIsQuotedAsTyped) {
  ExpectErrors({
      {"train --set env.n_envs=1e3 --print-config", "env.n_envs must be an integer (got 1e3)"},
      {"train --set ppo.lr=1e-400 --print-config", "ppo.lr must be > 0 (got 1e-400)"},
  });
}

TEST(CliErrors, AListFlagWithAnEmptyEntryIsRefusedAndTakesNoOtherFlag) {
  // `--phases ,` had no entry left after CLI11's split, and took the next argument: "unknown preset '--seeds'".
  ExpectErrors({
      {"reproduce --phases , --seeds 1", "--phases: must be a comma-separated list with no empty entry (got ',')"},
      {"reproduce --phases phase1,,phase2", "--phases: must be a comma-separated list with no empty entry (got "
                                            "'phase1,,phase2')"},
      {"reproduce --phases ''", "--phases: must be a comma-separated list with no empty entry (got '')"},
      {"ablate --groups theory-on, --seeds 1",
       "--groups: must be a comma-separated list with no empty entry (got 'theory-on,')"},
      {"bench env --suite --tasks ,", "--tasks: must be a comma-separated list with no empty entry (got ',')"},
  });
}

TEST(CliErrors, AFileSystemErrorNamesThePathAndTheReason) {
  // A symlink loop: std::filesystem throws from deep inside, and its what() started with "filesystem error:".
  const std::string loop = gridppo::test::TempPath("loop");
  std::filesystem::remove(loop);
  std::filesystem::create_symlink(loop, loop);
  const Result r = RunCli("eval '" + loop + "'");
  std::filesystem::remove(loop);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "gridppo: error: '" + loop + "': Too many levels of symbolic links (status)\n");
}

TEST(CliErrors, MissingFiles) {
  const std::string missing = gridppo::test::TempPath("missing.toml");
  ExpectErrors({
      {"train --config '" + missing + "' --print-config",
       "cannot read config file '" + missing + "' (No such file or directory)"},
      {"eval '" + gridppo::test::TempPath("no_run") + "'", "no checkpoint at " + gridppo::test::TempPath("no_run")},
      {"render --checkpoint '" + gridppo::test::TempPath("no_run") + "'", "no checkpoint at " + gridppo::test::TempPath("no_run")},
  });
}

TEST(CliErrors, UnwritableOutputDirectory) {
  // A path under a regular file cannot be created, whatever the user's permissions (tests may run as root).
  const std::string file = gridppo::test::TempPath("plain_file");
  std::ofstream(file) << "x";
  ExpectErrors({
      {"train --set env.size=5 --set run.total_timesteps=64 --set ppo.n_steps=64 --quiet --out '" + file + "/run'",
       "cannot create output directory " + file + "/run: Not a directory"},
      {"render --seed 1 --out '" + file + "/layout.png'",
       "cannot write " + file + "/layout.png: cannot create a temporary file: Not a directory"},
  });
  std::remove(file.c_str());
}

TEST(CliErrors, RenderModesAreChecked) {
  ExpectErrors({
      {"render", "render needs --seed S (draw a layout) or --checkpoint RUN (animate a policy)"},
      {"render --checkpoint x --out a.png", "--out must name a .gif file with --checkpoint (got 'a.png')"},
      {"render --checkpoint x --size 7", "--checkpoint excludes --size"},
  });
}

TEST(Cli, VersionAndHelp) {
  const Result v = RunCli("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_TRUE(std::regex_match(v.out, std::regex(R"(gridppo \d+\.\d+\.\d+ \((Release|Debug|RelWithDebInfo|MinSizeRel|)\)\n)")))
      << v.out;
  for (const char* sub : {"train", "eval", "reproduce", "ablate", "replay", "render", "bench"}) {
    const Result h = RunCli(std::string(sub) + " --help");
    EXPECT_EQ(h.code, 0) << sub;
    EXPECT_NE(h.out.find("Example"), std::string::npos) << sub << " --help has no examples";
  }
  const Result h = RunCli("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("gridppo render --checkpoint"), std::string::npos);
  // Whether this build spreads sweeps over MPI ranks; started without a launcher, the process is a single one.
  EXPECT_NE(h.out.find(gridppo::ppo::MpiBuilt() ? "MPI: on (" : "MPI: off (built without MPI"), std::string::npos)
      << h.out;
  if (gridppo::ppo::MpiBuilt()) {
    EXPECT_NE(h.out.find("this process: single process)"), std::string::npos) << h.out;
  }
}

}  // namespace
