// Async-signal-safe stop flag: the handler only touches a lock-free atomic and, on a repeat SIGINT, calls _exit.
#include "tools/stop_signal.h"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace gridppo::tools {
namespace {
std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free);

void Handle(int sig) {
  const int previous = g_stop.exchange(sig);
  if (previous != 0 && sig == SIGINT) {
    static const char kMsg[] = "\ngridppo: second interrupt, exiting now (the last checkpoint is intact)\n";
    (void)!write(STDERR_FILENO, kMsg, sizeof kMsg - 1);
    _exit(130);
  }
}
}  // namespace

void InstallStopSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = Handle;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int StopRequested() { return g_stop.load(std::memory_order_relaxed); }

int ExitCodeForSignal(int signal) { return 128 + signal; }

}  // namespace gridppo::tools
