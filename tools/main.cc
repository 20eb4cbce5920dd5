// gridppo: one entry point; argv -> subcommand check -> CLI11 subcommand -> the subcommand's callback -> exit code
// (0 ok, 2 for any user error: bad arguments, bad files, bad values).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "ppo/config_keys.h"
#include "ppo/errors.h"
#include "tools/commands.h"

namespace {

// CLI11 reports a stray first word as "A subcommand is required"; name it, list the valid ones and suggest the
// closest (at most 2 edits, or a third of its length) instead. Empty when argv names a subcommand or starts with a flag.
std::string SubcommandError(CLI::App& app, int argc, char** argv) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
  if (argc < 2) return "a subcommand is required (valid: " + CLI::detail::join(names, ", ") + ")";
  const std::string word = argv[1];
  if (word.empty() || word[0] == '-' || std::find(names.begin(), names.end(), word) != names.end()) return {};
  std::string message = "unknown subcommand '" + word + "' (valid: " + CLI::detail::join(names, ", ") + ")";
  const std::string* best = nullptr;
  size_t best_d = std::max<size_t>(2, word.size() / 3) + 1;  // a transposition costs 2
  for (const std::string& n : names) {
    const size_t d = gridppo::ppo::EditDistance(word, n);
    if (d < best_d) best = &n, best_d = d;
  }
  if (best) message += " (did you mean '" + *best + "'?)";
  return message;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gridppo: batched Minigrid RobotToExit engine and PPO/OPPO+ trainer"};
  app.set_version_flag("--version", std::string("gridppo ") + GRIDPPO_VERSION + " (" + GRIDPPO_BUILD_TYPE + ")");
  app.require_subcommand(1);
  app.footer(
      "Examples:\n"
      "  gridppo train --preset phase4 --set ppo.lr=3e-4 --out runs/p4\n"
      "  gridppo eval runs/p4\n"
      "  gridppo render --checkpoint runs/p4 --episodes 3 --out episode.gif\n"
      "  gridppo reproduce --seeds 3 --out runs/reproduce\n"
      "Run 'gridppo <subcommand> --help' for the subcommand's options.");
  int exit_code = 0;
  gridppo::tools::RegisterTrain(app, exit_code);
  gridppo::tools::RegisterEval(app);
  gridppo::tools::RegisterReproduce(app, exit_code);
  gridppo::tools::RegisterAblate(app, exit_code);
  gridppo::tools::RegisterReplay(app);
  gridppo::tools::RegisterRender(app);
  gridppo::tools::RegisterBench(app);
  gridppo::tools::RegisterBenchTrain(app);
  if (const std::string error = SubcommandError(app, argc, argv); !error.empty()) {
    std::fprintf(stderr, "gridppo: error: %s\n", error.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end parsing with a "success" error; every real parse error gets the one error format.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::fprintf(stderr, "gridppo: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    const gridppo::ppo::ErrorKind kind = gridppo::ppo::ClassifyError(e);
    std::fprintf(stderr, "gridppo: %s: %s\n", gridppo::ppo::ErrorLabel(kind), e.what());
    return gridppo::ppo::ExitCodeFor(kind);
  }
  return exit_code;
}
