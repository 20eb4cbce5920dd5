// gridppo: one entry point; argv -> subcommand check -> CLI11 subcommand -> the subcommand's callback -> stdout
// flushed and checked -> exit code (0 ok, 2 for any user error: bad arguments, bad files, bad values, and output that
// could not be written, stdout included, and memory that ran out).
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <new>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "ppo/communicator.h"
#include "ppo/config_keys.h"
#include "ppo/doing.h"
#include "ppo/errors.h"
#include "tools/commands.h"
#include "tools/standard_output.h"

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

// Every command's stdout (help, --print-config, tables, JSON lines) passes here on the way out: a write error
// anywhere in it (a full disk, /dev/full) makes the exit non-zero instead of leaving a short file. stdout is buffered
// whole up to 1 MiB when it is not a terminal, so the failing write is this flush and errno says why
// (tools/standard_output.h); replay, whose output is larger, checks each of its writes itself. An error already
// reported keeps its own message and code.
int CheckedStdout(int code) {
  const std::string why = gridppo::tools::FlushStandardOutput();
  if (why.empty()) return code;
  if (code != 0) return code;
  std::fprintf(stderr, "gridppo: error: cannot write to standard output (%s)\n", why.c_str());
  return 2;
}

// File descriptors 0-2 taken by /dev/null when the caller started us with them closed (`>&-`): open() hands out the
// lowest free number, so the run's first file (.lock, progress.csv) would otherwise become "standard output", and the
// --verbose table or a message would be written into it. Before anything else opens a file.
void HoldStandardDescriptors() {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    // The lowest free descriptor is fd itself, since 0..fd-1 are open by now.
    const int null_fd = ::open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
    if (null_fd != fd) std::_Exit(2);  // cannot happen but for a missing /dev/null; nothing may be written then
  }
}

// std::filesystem's what() reads "filesystem error: status: Too many levels of symbolic links [loop/x]": say the
// path first, then what is wrong with it, then the operation that found it.
std::string FilesystemMessage(const std::filesystem::filesystem_error& e) {
  std::string op = e.what();
  const std::string prefix = "filesystem error: ";
  if (op.rfind(prefix, 0) == 0) op.erase(0, prefix.size());
  const std::string reason = e.code().message();
  if (const size_t at = op.find(": " + reason); at != std::string::npos) op.erase(at);
  std::string paths = "'" + e.path1().string() + "'";
  if (!e.path2().empty()) paths += " and '" + e.path2().string() + "'";
  return paths + ": " + reason + " (" + op + ")";
}

}  // namespace

int main(int argc, char** argv) {
  HoldStandardDescriptors();
  // Under mpirun/srun this process is one MPI rank (reproduce and ablate spread their runs over the ranks); started
  // any other way it is a single process and MPI is never initialized. Finalized when main returns.
  gridppo::ppo::World world(&argc, &argv);
  // A closed pipe (`gridppo train --verbose 1 | head -1`) is a write error like any other, which the writer reports
  // and survives (training checkpoints and exits 2), not a signal that kills the process without a word.
  ::signal(SIGPIPE, SIG_IGN);
  // Named, so the usage line reads "gridppo ..." rather than the path the program was started by.
  CLI::App app{"gridppo: batched Minigrid RobotToExit engine and PPO/OPPO+ trainer", "gridppo"};
  static char stdout_buffer[std::size_t{1} << 20];  // glibc ignores the size unless it is given the buffer
  if (!::isatty(STDOUT_FILENO)) std::setvbuf(stdout, stdout_buffer, _IOFBF, sizeof stdout_buffer);
  app.set_version_flag("--version", std::string("gridppo ") + GRIDPPO_VERSION + " (" + GRIDPPO_BUILD_TYPE + ")");
  app.require_subcommand(1);
  app.footer(
      "Examples:\n"
      "  gridppo train --preset phase4 --set ppo.lr=3e-4 --out runs/p4\n"
      "  gridppo eval runs/p4\n"
      "  gridppo render --checkpoint runs/p4 --episodes 3 --out episode.gif\n"
      "  gridppo reproduce --seeds 3 --out runs/reproduce\n"
      "Run 'gridppo <subcommand> --help' for the subcommand's options.\n" +
      std::string(gridppo::ppo::MpiBuilt()
                      ? "MPI: on (mpirun -np R gridppo reproduce|ablate ... spreads the runs over R ranks, "
                        "mpirun -np R gridppo train ... one run's envs; this process: " + world.comm().Describe() + ")"
                      : "MPI: off (built without MPI: every command runs as one process)"));
  int exit_code = 0;
  gridppo::tools::RegisterTrain(app, exit_code);
  gridppo::tools::RegisterEval(app);
  gridppo::tools::RegisterReproduce(app, exit_code);
  gridppo::tools::RegisterAblate(app, exit_code);
  gridppo::tools::RegisterTasks(app);
  gridppo::tools::RegisterReplay(app);
  gridppo::tools::RegisterRender(app, exit_code);
  gridppo::tools::RegisterBench(app);
  gridppo::tools::RegisterBenchTrain(app);
  if (const std::string error = SubcommandError(app, argc, argv); !error.empty()) {
    std::fprintf(stderr, "gridppo: error: %s\n", error.c_str());
    return 2;
  }
  // The sweeps share their runs between ranks and train shares one run's envs; any other command would run R times
  // over the same files.
  if (const std::string sub = argc > 1 ? argv[1] : ""; world.comm().size() > 1 && sub != "reproduce" &&
                                                        sub != "ablate" && sub != "train" && sub.rfind("-", 0) != 0) {
    std::fprintf(stderr,
                 "gridppo: error: only train, reproduce and ablate run across MPI ranks (got '%s' on %d ranks); run "
                 "it without mpirun/srun\n",
                 sub.c_str(), world.comm().size());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end parsing with a "success" error; every real parse error gets the one error format.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
      // Through a string: CLI11 ends the text with std::endl, whose flush would fail before CheckedStdout sees why.
      std::ostringstream text;
      const int code = app.exit(e, text, std::cerr);
      std::fputs(text.str().c_str(), stdout);
      return CheckedStdout(code);
    }
    std::fprintf(stderr, "gridppo: error: %s\n", e.what());
    return CheckedStdout(2);
  } catch (const std::bad_alloc& e) {
    // Whatever ran out of memory unwound on its way here, so this message's few bytes are there again; the work
    // that failed named itself on the way out (ppo::Doing).
    const std::string doing = gridppo::ppo::Doing::TakeFailed();
    std::fprintf(stderr, "gridppo: error: out of memory%s%s (%s): free memory, raise the limit or ask for less\n",
                 doing.empty() ? "" : " ", doing.c_str(), e.what());
    return CheckedStdout(2);
  } catch (const std::filesystem::filesystem_error& e) {
    std::fprintf(stderr, "gridppo: error: %s\n", FilesystemMessage(e).c_str());
    return CheckedStdout(2);
  } catch (const std::exception& e) {
    const gridppo::ppo::ErrorKind kind = gridppo::ppo::ClassifyError(e);
    std::fprintf(stderr, "gridppo: %s: %s\n", gridppo::ppo::ErrorLabel(kind), e.what());
    return CheckedStdout(gridppo::ppo::ExitCodeFor(kind));
  }
  return CheckedStdout(exit_code);
}
