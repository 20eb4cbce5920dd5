// The process's allowed parallelism, read from TBB's global control in both back ends of ParallelFor (the CLI and
// the Python binding set it from --threads / run.threads).
#include "engine/parallel_for.h"

#include <tbb/global_control.h>

namespace gridppo::engine {

int AllowedParallelism() {
  return std::max(
      1, static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
}

}  // namespace gridppo::engine
