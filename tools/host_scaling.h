// `gridppo bench`'s host probe: engine::MeasureHostScaling before and after a benchmark's timed runs -> one printed
// line and the JSON object "host" {"before": {...}, "after": {...}}, each with the FMA-only rates on one and two
// threads, their ratio, and the rates of reading a 4 MiB buffer (past L2) on one and two threads. So every bench
// figure carries what the host gave pure compute in the same minutes (README, "Throughput"). Each probe takes about
// half a second.
//
// Threading: for the command's main thread, outside any parallel region of the benchmark.
#pragma once

#include <nlohmann/json.hpp>

#include "engine/host_probe.h"

namespace gridppo::tools {

// Five alternations of about 25 ms per side and kind on a team of two threads started for the probe.
engine::HostScaling ProbeHost();

// "host before / after: FMA-only loop 1 thread 108.9 / 107.6 G FMA/s, 2 threads 1.96x / 1.95x; reads of 4 MiB ..."
void PrintHostLine(const engine::HostScaling& before, const engine::HostScaling& after);
nlohmann::ordered_json HostJson(const engine::HostScaling& before, const engine::HostScaling& after);

}  // namespace gridppo::tools
