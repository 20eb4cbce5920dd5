// Running mean/variance (SB3 RunningMeanStd): batch -> per-column moments in the batch dtype -> float64 merge.
// Bit-exactness with numpy needs every product rounded before it is added: no fused multiply-add contraction.
#pragma GCC push_options  // popped at the end, so the pragma ends with this file in a unity build too
#pragma GCC optimize("fp-contract=off")

#include "ppo/running_mean_std.h"

#include <cassert>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace gridppo::ppo {

RunningMeanStd::RunningMeanStd(int dim)
    : mean_(static_cast<size_t>(dim), 0.0), var_(static_cast<size_t>(dim), 1.0), moments32_(2 * static_cast<size_t>(dim)),
      moments64_(2 * static_cast<size_t>(dim)) {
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

// numpy's mean/var of a one-column batch (ret_rms's [n_envs] returns) in the array's own dtype T: the reduction
// runs along a contiguous axis, so numpy sums pairwise; divided by the row count converted to T; var is the mean
// of squared T deviations from that T mean (ddof 0).
template <typename T>
void OneColumnMoments(const T* batch, int rows, T* dev_scratch, T* mean_out, T* var_out) {
  const T n = static_cast<T>(rows);
  const T mean = static_cast<T>(PairwiseSum(batch, rows) / n);
  for (int r = 0; r < rows; ++r) {
    const T dev = static_cast<T>(batch[r] - mean);
    dev_scratch[r] = static_cast<T>(dev * dev);
  }
  *mean_out = mean;
  *var_out = static_cast<T>(PairwiseSum(dev_scratch, rows) / n);
}

}  // namespace

template <typename T>
void RunningMeanStd::UpdateImpl(const T* batch, int rows, std::vector<T>& scratch) {
  const int dim = this->dim();
  if (dim == 1) {
    if (scratch.size() < static_cast<size_t>(rows)) scratch.resize(static_cast<size_t>(rows));
    T bm, bv;
    OneColumnMoments(batch, rows, scratch.data(), &bm, &bv);
    MergeColumn(0, static_cast<double>(bm), static_cast<double>(bv), static_cast<double>(rows));
  } else {
    // With several columns numpy's iterator runs across a row in its inner loop, so each column is summed row
    // after row; one pass per row over all columns makes those same additions and runs on vector registers.
    T* __restrict bm;
    if constexpr (std::is_same_v<T, float>) {
      bm = moments32_.data();
    } else {
      bm = moments64_.data();
    }
    T* __restrict bv = bm + dim;
    const T n = static_cast<T>(rows);
    for (int d = 0; d < dim; ++d) bm[d] = batch[d];
    for (int r = 1; r < rows; ++r) {
      const T* row = batch + static_cast<size_t>(r) * dim;
      for (int d = 0; d < dim; ++d) bm[d] = static_cast<T>(bm[d] + row[d]);
    }
    // x / 1 is x, so one row (the study's single env, every rollout step) skips the two divisions by the count.
    if (rows > 1) {
      for (int d = 0; d < dim; ++d) bm[d] = static_cast<T>(bm[d] / n);
    }
    for (int d = 0; d < dim; ++d) {
      const T dev = static_cast<T>(batch[d] - bm[d]);
      bv[d] = static_cast<T>(dev * dev);
    }
    for (int r = 1; r < rows; ++r) {
      const T* row = batch + static_cast<size_t>(r) * dim;
      for (int d = 0; d < dim; ++d) {
        const T dev = static_cast<T>(row[d] - bm[d]);
        bv[d] = static_cast<T>(bv[d] + static_cast<T>(dev * dev));
      }
    }
    if (rows > 1) {
      for (int d = 0; d < dim; ++d) bv[d] = static_cast<T>(bv[d] / n);
    }
    // update_from_moments for every column at once (the same operations as MergeColumn).
    double* __restrict mean = mean_.data();
    double* __restrict var = var_.data();
    const double count = count_;
    const double batch_count = static_cast<double>(rows);
    const double tot_count = count + batch_count;
    for (int d = 0; d < dim; ++d) {
      const double delta = static_cast<double>(bm[d]) - mean[d];
      const double new_mean = mean[d] + delta * batch_count / tot_count;
      const double m_a = var[d] * count;
      const double m_b = static_cast<double>(bv[d]) * batch_count;
      const double m_2 = m_a + m_b + delta * delta * count * batch_count / tot_count;
      mean[d] = new_mean;
      var[d] = m_2 / tot_count;
    }
  }
  count_ = static_cast<double>(rows) + count_;
}

void RunningMeanStd::Update(const float* batch, int rows, [[maybe_unused]] int dim) {
  assert(rows >= 1 && dim == this->dim());
  UpdateImpl(batch, rows, scratch32_);
}

void RunningMeanStd::Update(const double* batch, int rows, [[maybe_unused]] int dim) {
  assert(rows >= 1 && dim == this->dim());
  UpdateImpl(batch, rows, scratch64_);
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

#pragma GCC pop_options
