// The flush and its errno; see standard_output.h.
#include "tools/standard_output.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <stdexcept>

namespace gridppo::tools {

std::string FlushStandardOutput() {
  errno = 0;
  std::cout.flush();
  const bool flushed = std::fflush(stdout) == 0;
  const int err = errno;
  if (flushed && !std::ferror(stdout) && !std::cout.fail()) return {};
  return err != 0 ? std::strerror(err) : "write error";
}

void RequireStandardOutputWritten() {
  if (const std::string why = FlushStandardOutput(); !why.empty()) {
    throw std::runtime_error("cannot write to standard output (" + why + ")");
  }
}

}  // namespace gridppo::tools
