// What this process has used so far, for the bench commands' figures: CPU seconds over every thread (user +
// system), the resident set now and its peak. Thread-safe: all read the kernel's counters of the whole process.
#pragma once

namespace gridppo::tools {

// User + system CPU time of the whole process so far (every thread), in seconds.
double ProcessCpuSeconds();
// The peak resident set size so far, in KiB. The bench commands' host probe (host_scaling.h) touches 8 MiB of its
// own, so their peak counts it; CurrentRssKiB taken while the benchmark's state is alive does not.
long PeakRssKiB();
// The resident set size now, in KiB (/proc/self/statm; 0 where it cannot be read).
long CurrentRssKiB();

}  // namespace gridppo::tools
