// What this process has used so far, for the bench commands' figures: CPU seconds over every thread (user +
// system) and the peak resident set. Thread-safe: both read the kernel's counters of the whole process.
#pragma once

namespace gridppo::tools {

// User + system CPU time of the whole process so far (every thread), in seconds.
double ProcessCpuSeconds();
// The peak resident set size so far, in KiB.
long PeakRssKiB();

}  // namespace gridppo::tools
