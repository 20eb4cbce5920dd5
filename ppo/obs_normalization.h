// The one obs normalization every loop uses: raw obs rows (the engine's uint8 cells, or float32) and a set of
// statistics -> clip((f64(x) - mean) / std, +-clip_obs) -> float32 policy input. VecNormalize applies it with its
// live statistics; a Policy carries a snapshot of them to the actors, so both sides compute the same bits.
//
// std = sqrt(var + eps) is taken once, when the statistics change (VecNormalize) or are snapshotted (Policy), not
// per row: the same correctly rounded sqrt either way, so the result is bit-identical to SB3's per-call numpy.
//
// Threading: a view over statistics it does not own; Apply is const and may run on many threads at once while
// nobody changes the statistics.
#pragma once

#include <cstdint>
#include <span>

namespace gridppo::ppo {

struct ObsNormalization {
  bool enabled = false;             // false: a plain conversion to float32 (norm.norm_obs off)
  double clip = 0;                  // norm.clip_obs
  std::span<const double> mean;     // [dim]
  std::span<const double> std_dev;  // [dim] sqrt(var + eps)

  int dim() const { return static_cast<int>(mean.size()); }
  // rows x dim in, rows x dim out.
  void Apply(const float* obs, float* out, int rows) const;
  void Apply(const std::uint8_t* obs, float* out, int rows) const;
};

// sqrt(var[d] + eps) for every d, into std_dev_out.
void StdDevOf(std::span<const double> var, double eps, std::span<double> std_dev_out);

}  // namespace gridppo::ppo
