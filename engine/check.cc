// The out-of-line failure path of GRIDPPO_CHECK.
#include "engine/check.h"

#include <cstdio>
#include <cstdlib>

namespace gridppo::engine {

void CheckFailed(const char* condition, const char* what, const char* file, int line) {
  std::fprintf(stderr, "gridppo: internal check failed: %s (%s) at %s:%d\n", what, condition, file, line);
  std::fflush(stderr);
  std::abort();
}

}  // namespace gridppo::engine
