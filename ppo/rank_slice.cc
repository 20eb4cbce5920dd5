// SliceOf: the split and the refusals.
#include "ppo/rank_slice.h"

#include <fmt/format.h>

namespace gridppo::ppo {

RankSlice SliceOf(const Config& cfg, int rank, int ranks) {
  const int n = cfg.env.n_envs;
  if (ranks > 1) {
    if (n % ranks != 0) {
      throw ConfigError(fmt::format(
          "env.n_envs = {} cannot be split over {} ranks: data-parallel training needs a multiple of the rank count",
          n, ranks));
    }
    if (cfg.oppo.bonus == BonusKind::kElliptical && cfg.run.mode == RunMode::kSync) {
      throw ConfigError(fmt::format(
          "oppo.bonus = \"elliptical\" with run.mode = \"sync\" shares one Lambda over all envs in env order, "
          "which {} ranks cannot split; use run.mode = \"async\" (one Lambda per env block) or another bonus",
          ranks));
    }
  }
  const int per = n / ranks;
  return {.rank = rank, .ranks = ranks, .first_env = rank * per, .n_envs = per};
}

}  // namespace gridppo::ppo
