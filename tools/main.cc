// gridppo: one entry point; argv -> CLI11 subcommand -> the subcommand's Run function -> exit code.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  CLI::App app{"gridppo: batched Minigrid RobotToExit engine and PPO/OPPO+ trainer"};
  app.set_version_flag("--version", std::string("gridppo ") + GRIDPPO_VERSION + " (" + GRIDPPO_BUILD_TYPE + ")");
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return 0;
}
