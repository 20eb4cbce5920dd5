// Standard output as a checked write: what a command printed -> std::cout / stdout buffers -> flushed here -> an
// error naming why the write failed. main() checks every command's output this way when it ends; a command whose
// output must reach the user before it changes a file (eval prints its result, then replaces RUN/eval.json) checks it
// at that point, so that a failed print leaves the file as it was.
//
// Threading: main thread only (the commands' output).
#pragma once

#include <string>

namespace gridppo::tools {

// Flushes std::cout and stdout. Empty when everything written so far reached the file descriptor, else the reason
// ("No space left on device"). A failed stream stays failed, so a later call reports it again.
std::string FlushStandardOutput();

// FlushStandardOutput, throwing std::runtime_error "cannot write to standard output (REASON)" on a failure.
void RequireStandardOutputWritten();

}  // namespace gridppo::tools
