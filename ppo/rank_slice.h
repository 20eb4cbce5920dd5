// Which of a run's envs one rank of a data-parallel job steps: env.n_envs split into equal, contiguous slices in
// rank order (rank r holds global envs [r * n / R, (r + 1) * n / R)). Layouts and actions are keyed by the global
// index, so a slice draws what the same envs draw in one process. Equal slices keep every per-env checkpoint
// tensor a plain concatenation of the ranks' parts.
//
// Threading: plain values.
#pragma once

#include <string>

#include "ppo/config.h"

namespace gridppo::ppo {

struct RankSlice {
  int rank = 0;
  int ranks = 1;
  int first_env = 0;  // global index of this rank's env 0
  int n_envs = 1;     // envs on this rank
  bool data_parallel() const { return ranks > 1; }
};

// The slice of rank `rank` of `ranks`. Throws ConfigError, naming the key and value, for what data-parallel
// training cannot split: env.n_envs not a multiple of the rank count (which also covers run.loop = "study": its
// one env), and an elliptical bonus shared by all envs in sync mode (its Lambda is fed in global env order at every step).
RankSlice SliceOf(const Config& cfg, int rank, int ranks);

}  // namespace gridppo::ppo
