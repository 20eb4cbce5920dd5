// RankMoments: local float64 moments, one Allgather, the merge in rank order.
#include "ppo/rank_moments.h"

#include <algorithm>
#include <cassert>

namespace gridppo::ppo {

RankMoments::RankMoments(Communicator& comm, int dim)
    : comm_(comm),
      dim_(dim),
      mine_(1 + 2 * static_cast<size_t>(dim)),
      gathered_(mine_.size() * static_cast<size_t>(comm.size())),
      mean_(static_cast<size_t>(dim)),
      var_(static_cast<size_t>(dim)) {
  assert(dim >= 1);
}

void RankMoments::Update(RunningMeanStd& rms, const float* batch, int rows) {
  if (const double count = GatherImpl(batch, rows); count > 0) rms.UpdateFromMoments(mean_.data(), var_.data(), count);
}
void RankMoments::Update(RunningMeanStd& rms, const double* batch, int rows) {
  if (const double count = GatherImpl(batch, rows); count > 0) rms.UpdateFromMoments(mean_.data(), var_.data(), count);
}
double RankMoments::Gather(const float* batch, int rows) { return GatherImpl(batch, rows); }

template <typename T>
double RankMoments::GatherImpl(const T* batch, int rows) {
  double* mean = mine_.data() + 1;
  double* m2 = mean + dim_;
  mine_[0] = rows;
  std::fill(mine_.begin() + 1, mine_.end(), 0.0);
  for (int r = 0; r < rows; ++r) {
    for (int d = 0; d < dim_; ++d) mean[d] += static_cast<double>(batch[static_cast<size_t>(r) * dim_ + d]);
  }
  for (int d = 0; d < dim_ && rows > 0; ++d) mean[d] /= rows;
  for (int r = 0; r < rows; ++r) {
    for (int d = 0; d < dim_; ++d) {
      const double x = static_cast<double>(batch[static_cast<size_t>(r) * dim_ + d]) - mean[d];
      m2[d] += x * x;
    }
  }
  comm_.Allgather(mine_, gathered_);
  return Merge(gathered_, comm_.size(), dim_, mean_, var_);
}

double RankMoments::Merge(const std::vector<double>& gathered, int ranks, int dim, std::vector<double>& mean,
                          std::vector<double>& var) {
  const size_t stride = 1 + 2 * static_cast<size_t>(dim);
  std::fill(mean.begin(), mean.end(), 0.0);
  std::fill(var.begin(), var.end(), 0.0);  // holds M2 until the end
  double n = 0;
  for (int r = 0; r < ranks; ++r) {
    const double* part = gathered.data() + static_cast<size_t>(r) * stride;
    const double nb = part[0];
    if (nb == 0) continue;
    const double total = n + nb;
    for (int d = 0; d < dim; ++d) {
      const double delta = part[1 + d] - mean[d];
      mean[d] += delta * nb / total;
      var[d] += part[1 + dim + d] + delta * delta * n * nb / total;
    }
    n = total;
  }
  for (int d = 0; d < dim && n > 0; ++d) var[d] /= n;
  return n;
}

}  // namespace gridppo::ppo
