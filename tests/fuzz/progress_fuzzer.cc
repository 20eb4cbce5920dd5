// libFuzzer: one byte (the checkpoint's update, 0..15) + arbitrary bytes as progress.csv -> ProgressToKeep, the
// check a resume runs before appending, over a few of the logger's columns (the check treats every column alike but
// time/iterations; the seeds use these). ProgressCsvError is the expected answer to bad input; an accepted file must
// give a prefix of itself that ends at a line, holds exactly the header and `update` rows, and is accepted again
// unchanged.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "ppo/progress_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gridppo::ppo;
  if (size == 0) return 0;
  static const std::vector<std::string> columns = {"train/approx_kl", "train/loss", "time/iterations",
                                                   "time/total_timesteps", "rollout/ep_rew_mean", "time/rss_mib"};
  const int64_t update = data[0] % 16;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string kept;
  try {
    kept = ProgressToKeep(text, columns, update, "fuzz.csv");
  } catch (const ProgressCsvError&) {
    return 0;
  }
  if (text.substr(0, kept.size()) != kept) __builtin_trap();
  if (!kept.empty()) {
    size_t lines = 0;
    for (char c : kept) lines += c == '\n';
    if (kept.back() != '\n' || lines != static_cast<size_t>(update) + 1) __builtin_trap();
  }
  if (ProgressToKeep(kept, columns, update, "fuzz.csv") != kept && !kept.empty()) __builtin_trap();
  return 0;
}
