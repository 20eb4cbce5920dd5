// SIGINT/SIGTERM -> a flag the training loop polls between updates. The first signal asks for a clean stop (finish
// the update, checkpoint, flush logs); a second SIGINT exits at once, which still loses nothing because every
// checkpoint is written atomically.
//
// Threading: Install once from the main thread; Requested()/Signal() from any thread (lock-free atomics only, as a
// signal handler requires).
#pragma once

namespace gridppo::tools {

void InstallStopSignalHandlers();
// 0 when no stop was requested, else the signal number (SIGINT or SIGTERM).
int StopRequested();
// The exit code for a run stopped by that signal: 130 for SIGINT, 143 for SIGTERM.
int ExitCodeForSignal(int signal);

}  // namespace gridppo::tools
