// One batch's moments over the ranks of a data-parallel run: each rank's rows -> its count, mean and M2 (float64,
// two passes) -> Allgather -> Chan et al.'s parallel merge in rank order -> the whole batch's mean and population
// variance -> RunningMeanStd::UpdateFromMoments. Every rank merges the same gathered numbers in the same order, so
// every rank ends with the same statistics bit for bit. Against one process holding all the rows the result differs
// only by float summation order (numpy sums a float32 batch row by row in float32; here each rank sums in float64).
//
// Threading: the learner thread, at the same point on every rank (it calls a collective).
#pragma once

#include <vector>

#include "ppo/communicator.h"
#include "ppo/running_mean_std.h"

namespace gridppo::ppo {

class RankMoments {
 public:
  RankMoments(Communicator& comm, int dim);
  // batch: this rank's [rows][dim] row-major (rows >= 0; a rank may hold none). No allocation.
  void Update(RunningMeanStd& rms, const float* batch, int rows);
  void Update(RunningMeanStd& rms, const double* batch, int rows);
  // The whole batch's moments without a running statistic: returns its row count over all ranks; mean() and
  // var() then hold its mean and population variance.
  double Gather(const float* batch, int rows);
  const std::vector<double>& mean() const { return mean_; }
  const std::vector<double>& var() const { return var_; }

  // The merge itself, on a gathered [ranks][1 + 2 dim] array of (count, mean[dim], M2[dim]): the whole batch's
  // count, mean and population variance.
  static double Merge(const std::vector<double>& gathered, int ranks, int dim, std::vector<double>& mean,
                      std::vector<double>& var);

 private:
  template <typename T>
  double GatherImpl(const T* batch, int rows);

  Communicator& comm_;
  int dim_;
  std::vector<double> mine_, gathered_, mean_, var_;
};

}  // namespace gridppo::ppo
