// The probe around `gridppo bench`'s timed runs; see host_scaling.h.
#include "tools/host_scaling.h"

#include <fmt/format.h>

namespace gridppo::tools {

engine::HostScaling ProbeHost() {
  // No spin after a loop: the helper would share the core with the one-thread side that follows.
  engine::WorkerTeam team(2, std::chrono::microseconds{0});
  return engine::MeasureHostScaling(team, 0.025, 5);
}

void PrintHostLine(const engine::HostScaling& before, const engine::HostScaling& after) {
  fmt::print(
      "host before / after: FMA-only loop 1 thread {:.1f} / {:.1f} G FMA/s, 2 threads {:.2f}x / {:.2f}x; reads of 4 MiB "
      "1 thread {:.1f} / {:.1f} GB/s, 2 threads {:.1f} / {:.1f} GB/s\n",
      before.fma_per_s_one / 1e9, after.fma_per_s_one / 1e9, before.ratio, after.ratio,
      before.read_bytes_per_s_one / 1e9, after.read_bytes_per_s_one / 1e9, before.read_bytes_per_s_two / 1e9,
      after.read_bytes_per_s_two / 1e9);
}

nlohmann::ordered_json HostJson(const engine::HostScaling& before, const engine::HostScaling& after) {
  const auto one = [](const engine::HostScaling& s) {
    nlohmann::ordered_json j;
    j["fma_per_s_1_thread"] = s.fma_per_s_one;
    j["fma_per_s_2_threads"] = s.fma_per_s_two;
    j["two_thread_scaling"] = s.ratio;
    j["read_bytes_per_s_1_thread"] = s.read_bytes_per_s_one;
    j["read_bytes_per_s_2_threads"] = s.read_bytes_per_s_two;
    return j;
  };
  nlohmann::ordered_json j;
  j["before"] = one(before);
  j["after"] = one(after);
  return j;
}

}  // namespace gridppo::tools
