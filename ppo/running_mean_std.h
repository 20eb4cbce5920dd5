// Running mean/variance of a stream of row batches (SB3's RunningMeanStd): batch rows -> moments -> merged stats.
//
// Mirrors stable_baselines3/common/running_mean_std.py bit for bit: the stats are float64, start at mean 0, var 1,
// count 1e-4, and each batch is merged with the parallel-variance formula (update_from_moments). The batch moments
// keep the batch's dtype, as numpy's mean/var do: a float32 batch gets float32 moments, a float64 batch float64
// ones (population variance). That difference is visible (~1e-6 relative), so both exist. Sums follow numpy's
// order: row after row per column for dim > 1, numpy's pairwise summation for dim == 1.
//
// Threading: not thread-safe; one owner (the learner thread) calls everything.
#pragma once

#include <span>
#include <vector>

namespace gridppo::ppo {

class RunningMeanStd {
 public:
  static constexpr double kInitialCount = 1e-4;

  explicit RunningMeanStd(int dim);

  // batch is [rows][dim] row-major; rows >= 1 (n_envs rows per VecNormalize step). No allocation after the first
  // call with a given row count.
  void Update(const float* batch, int rows, int dim);
  void Update(const double* batch, int rows, int dim);
  // Merges precomputed moments (each of length dim()), exactly as SB3's update_from_moments.
  void UpdateFromMoments(const double* batch_mean, const double* batch_var, double batch_count);

  int dim() const { return static_cast<int>(mean_.size()); }
  const std::vector<double>& mean() const { return mean_; }
  const std::vector<double>& var() const { return var_; }
  double count() const { return count_; }

  // Replaces the whole state (checkpoint import). Throws std::invalid_argument on a size mismatch or a count <= 0.
  void SetState(std::span<const double> mean, std::span<const double> var, double count);

 private:
  // Merges one column's moments; the count advances once per batch in the caller.
  void MergeColumn(int d, double batch_mean, double batch_var, double batch_count);
  template <typename T>
  void UpdateImpl(const T* batch, int rows, std::vector<T>& scratch);

  std::vector<double> mean_;
  std::vector<double> var_;
  double count_ = kInitialCount;
  // Squared deviations of a one-column batch, which numpy sums pairwise.
  std::vector<float> scratch32_;
  std::vector<double> scratch64_;
  // Batch means then variances, [2 * dim], in the batch's dtype.
  std::vector<float> moments32_;
  std::vector<double> moments64_;
};

}  // namespace gridppo::ppo
