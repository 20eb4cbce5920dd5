// Running mean/variance (SB3 RunningMeanStd): batch -> per-column moments in the batch dtype -> float64 merge.
// Bit-exactness with numpy needs every product rounded before it is added: no fused multiply-add contraction.
#pragma GCC optimize("fp-contract=off")

#include "ppo/running_mean_std.h"

#include <cassert>
#include <stdexcept>
#include <string>

namespace gridppo::ppo {

RunningMeanStd::RunningMeanStd(int dim) : mean_(static_cast<size_t>(dim), 0.0), var_(static_cast<size_t>(dim), 1.0) {
  assert(dim >= 1);
}

void RunningMeanStd::MergeColumn(int d, double batch_mean, double batch_var, double batch_count) {
  // Operation order copied from update_from_moments so that rounding matches numpy's float64 evaluation.
  const double mean = mean_[d];
  const double var = var_[d];
  const double delta = batch_mean - mean;
  const double tot_count = count_ + batch_count;
  const double new_mean = mean + delta * batch_count / tot_count;
  const double m_a = var * count_;
  const double m_b = batch_var * batch_count;
  const double m_2 = m_a + m_b + delta * delta * count_ * batch_count / (count_ + batch_count);
  mean_[d] = new_mean;
  var_[d] = m_2 / (count_ + batch_count);
}

namespace {

// numpy's mean/var over axis 0 in the array's own dtype T: the rows are summed in order into a T accumulator, then
// divided by the row count (converted to T); var is the mean of squared T deviations from that T mean (ddof 0).
template <typename T>
void ColumnMoments(const T* batch, int rows, int dim, int d, T* mean_out, T* var_out) {
  T sum = batch[d];
  for (int r = 1; r < rows; ++r) sum = static_cast<T>(sum + batch[static_cast<size_t>(r) * dim + d]);
  const T n = static_cast<T>(rows);
  const T mean = static_cast<T>(sum / n);
  T dev = static_cast<T>(batch[d] - mean);
  T sq_sum = static_cast<T>(dev * dev);
  for (int r = 1; r < rows; ++r) {
    dev = static_cast<T>(batch[static_cast<size_t>(r) * dim + d] - mean);
    sq_sum = static_cast<T>(sq_sum + static_cast<T>(dev * dev));
  }
  *mean_out = mean;
  *var_out = static_cast<T>(sq_sum / n);
}

}  // namespace

void RunningMeanStd::Update(const float* batch, int rows, int dim) {
  assert(rows >= 1 && dim == this->dim());
  for (int d = 0; d < dim; ++d) {
    float bm, bv;
    ColumnMoments(batch, rows, dim, d, &bm, &bv);
    MergeColumn(d, static_cast<double>(bm), static_cast<double>(bv), static_cast<double>(rows));
  }
  count_ = static_cast<double>(rows) + count_;
}

void RunningMeanStd::Update(const double* batch, int rows, int dim) {
  assert(rows >= 1 && dim == this->dim());
  for (int d = 0; d < dim; ++d) {
    double bm, bv;
    ColumnMoments(batch, rows, dim, d, &bm, &bv);
    MergeColumn(d, bm, bv, static_cast<double>(rows));
  }
  count_ = static_cast<double>(rows) + count_;
}

void RunningMeanStd::UpdateFromMoments(const double* batch_mean, const double* batch_var, double batch_count) {
  for (int d = 0; d < dim(); ++d) MergeColumn(d, batch_mean[d], batch_var[d], batch_count);
  count_ = batch_count + count_;
}

void RunningMeanStd::SetState(std::span<const double> mean, std::span<const double> var, double count) {
  if (mean.size() != mean_.size() || var.size() != var_.size()) {
    throw std::invalid_argument("running mean/std state must have dim " + std::to_string(mean_.size()) +
                                " (got mean " + std::to_string(mean.size()) + ", var " + std::to_string(var.size()) +
                                ")");
  }
  if (!(count > 0)) throw std::invalid_argument("running mean/std count must be > 0 (got " + std::to_string(count) + ")");
  for (double v : var) {
    if (!(v >= 0)) throw std::invalid_argument("running mean/std var must be >= 0 (got " + std::to_string(v) + ")");
  }
  mean_.assign(mean.begin(), mean.end());
  var_.assign(var.begin(), var.end());
  count_ = count;
}

}  // namespace gridppo::ppo
