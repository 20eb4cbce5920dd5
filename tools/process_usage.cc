// The process's CPU time and peak RSS; see process_usage.h.
#include "tools/process_usage.h"

#include <sys/resource.h>
#include <time.h>

namespace gridppo::tools {

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

long PeakRssKiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace gridppo::tools
