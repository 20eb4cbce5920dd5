// gridppo: one entry point; argv -> CLI11 subcommand -> the subcommand's callback -> exit code
// (0 ok, 2 for any user error: bad arguments, bad files, bad values).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "tools/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"gridppo: batched Minigrid RobotToExit engine and PPO/OPPO+ trainer"};
  app.set_version_flag("--version", std::string("gridppo ") + GRIDPPO_VERSION + " (" + GRIDPPO_BUILD_TYPE + ")");
  app.require_subcommand(1);
  int exit_code = 0;
  gridppo::tools::RegisterTrain(app, exit_code);
  gridppo::tools::RegisterEval(app);
  gridppo::tools::RegisterReproduce(app);
  gridppo::tools::RegisterAblate(app);
  gridppo::tools::RegisterReplay(app);
  gridppo::tools::RegisterRender(app);
  gridppo::tools::RegisterBench(app);
  gridppo::tools::RegisterBenchTrain(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gridppo: error: %s\n", e.what());
    return 2;
  }
  return exit_code;
}
