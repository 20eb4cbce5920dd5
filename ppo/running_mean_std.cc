// Running mean/variance (SB3 RunningMeanStd): batch -> per-column moments in the batch dtype -> float64 merge.
// Bit-exactness with numpy needs every product rounded before it is added: no fused multiply-add contraction.
#pragma GCC optimize("fp-contract=off")

#include "ppo/running_mean_std.h"

#include <cassert>
#include <cstddef>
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

// numpy's pairwise summation (umath loops, pairwise_sum), used when a reduction runs along a contiguous axis:
// below 8 items a plain loop, up to 128 eight interleaved partial sums, above that a split in two halves.
template <typename T>
T PairwiseSum(const T* a, std::ptrdiff_t n) {
  if (n < 8) {
    T res = 0;
    for (std::ptrdiff_t i = 0; i < n; ++i) res = static_cast<T>(res + a[i]);
    return res;
  }
  if (n <= 128) {
    T r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    std::ptrdiff_t i = 8;
    for (; i < n - (n % 8); i += 8) {
      for (int j = 0; j < 8; ++j) r[j] = static_cast<T>(r[j] + a[i + j]);
    }
    T res = static_cast<T>(static_cast<T>(static_cast<T>(r[0] + r[1]) + static_cast<T>(r[2] + r[3])) +
                           static_cast<T>(static_cast<T>(r[4] + r[5]) + static_cast<T>(r[6] + r[7])));
    for (; i < n; ++i) res = static_cast<T>(res + a[i]);
    return res;
  }
  std::ptrdiff_t n2 = n / 2;
  n2 -= n2 % 8;
  return static_cast<T>(PairwiseSum(a, n2) + PairwiseSum(a + n2, n - n2));
}

// numpy's mean/var over axis 0 in the array's own dtype T, then divided by the row count converted to T; var is
// the mean of squared T deviations from that T mean (ddof 0). The summation order follows numpy's iterator: with
// several columns the inner loop runs across a row, so each column is summed row after row; with one column
// (ret_rms's [n_envs] returns) the reduction is along a contiguous axis and numpy sums pairwise.
template <typename T>
void ColumnMoments(const T* batch, int rows, int dim, int d, T* dev_scratch, T* mean_out, T* var_out) {
  const T n = static_cast<T>(rows);
  if (dim == 1) {
    const T mean = static_cast<T>(PairwiseSum(batch, rows) / n);
    for (int r = 0; r < rows; ++r) {
      const T dev = static_cast<T>(batch[r] - mean);
      dev_scratch[r] = static_cast<T>(dev * dev);
    }
    *mean_out = mean;
    *var_out = static_cast<T>(PairwiseSum(dev_scratch, rows) / n);
    return;
  }
  T sum = batch[d];
  for (int r = 1; r < rows; ++r) sum = static_cast<T>(sum + batch[static_cast<size_t>(r) * dim + d]);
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
    if (dim == 1 && scratch32_.size() < static_cast<size_t>(rows)) scratch32_.resize(rows);
    ColumnMoments(batch, rows, dim, d, scratch32_.data(), &bm, &bv);
    MergeColumn(d, static_cast<double>(bm), static_cast<double>(bv), static_cast<double>(rows));
  }
  count_ = static_cast<double>(rows) + count_;
}

void RunningMeanStd::Update(const double* batch, int rows, int dim) {
  assert(rows >= 1 && dim == this->dim());
  for (int d = 0; d < dim; ++d) {
    double bm, bv;
    if (dim == 1 && scratch64_.size() < static_cast<size_t>(rows)) scratch64_.resize(rows);
    ColumnMoments(batch, rows, dim, d, scratch64_.data(), &bm, &bv);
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
