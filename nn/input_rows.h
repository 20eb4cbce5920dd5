// The input features a training pass can skip: observations [dim x n] -> the rows that are nonzero in some column
// (the live rows, ascending), and the three moves that let a network's first layers run on those rows alone:
//   Select:        an observation column [dim] -> its live rows [count]      (the minibatch gather)
//   CompactPacked: a first layer's PackDense block over dim inputs -> the same layer's block over the live rows
//   Expand:        dL/dW^T over the live rows [count x out] -> dL/dW^T [dim x out], +0 in the other rows
//
// Why it changes no bit (float32, finite weights): every product is a chain s = +0, then s = fma(w, x, s)
// (dense_forward.h, dense_backward.h). A term with x = +-0 adds w * x = +-0, and s is never -0 (an exact zero sum
// is +0 in round-to-nearest), so s is unchanged. So W x + b over the live rows is W x + b over all of them, bit for
// bit, and the skipped rows of x dz^T are the +0 that the full chains would give. (One corner: a first product
// smaller than 2^-149 in magnitude rounds to -0, and a skipped term would then have made that +0: a sign of zero,
// only while every product so far has underflowed.) That holds where the backward keeps the fixed order
// (kInputRowsExact: AVX2 or AVX-512); Eigen's GEMM, the backward of portable builds, picks its kernel by row index,
// so a compacted dW can round differently there.
// The study's observations leave a third of the rows at zero in every sample (the state channel of every cell, and
// the colour of the agent's own cell), and the first layers are about 60% of a pass's multiply-adds.
//
// Threading: Reset and Observe are for one thread; the const members are safe from any number of threads.
#pragma once
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "nn/dense_backward.h"

namespace gridppo::nn {

// Whether a pass on the live rows gives the full pass's bits in this build: the forward always does, the backward
// where its products follow the fixed order (dense_backward.h).
inline constexpr bool kInputRowsExact = kDenseBackwardFixedOrder;

class InputRows {
 public:
  // Every row of a dim-row input is live (nothing is skipped).
  explicit InputRows(int dim = 0);

  // No row is live: the rows of no observation at all. Allocates only when dim grows.
  void Reset(int dim);
  // Adds the rows that are nonzero in some column of obs: dim() floats per column, n columns, column c at
  // obs + c * dim(). -0 counts as zero.
  void Observe(const float* obs, std::size_t n);

  int dim() const { return dim_; }
  int count() const { return static_cast<int>(rows_.size()); }
  bool all() const { return count() == dim_; }
  std::span<const int> rows() const { return rows_; }

  // x: dim() floats -> out: count() floats, x's live rows in ascending order.
  void Select(const float* x, float* out) const;
  // packed: PackDense(w, b, dim(), out) (dense_forward.h) -> PackDense of the same layer restricted to the live
  // columns of w, in place: the live rows of W^T in order, then b. What DenseForward runs with in = count().
  void CompactPacked(float* packed, int out) const;
  // compact: [count() x out], column-major (ld = count()) -> grad_wt: [dim() x out] (ld = dim()), row rows()[j] of
  // column o = compact[j + o * count()], +0 in every other row.
  void Expand(const float* compact, int out, float* grad_wt) const;

 private:
  int dim_ = 0;
  std::vector<int> rows_;
  std::vector<unsigned> seen_;  // per row, the OR of its magnitudes' bits over every Observe since Reset
  // Expand's plan, one entry per 8 rows of the full column, chunk t = [8 t, 8 t + 8): the live rows there are the
  // compact column's [first_[t], first_[t] + live_[t]), and lane r of the chunk takes element lane_[t][r] of that
  // run. A dead lane takes element 7, which is past the run whenever the chunk has a dead lane, so it reads the
  // masked load's +0. Rebuilt whenever rows_ changes.
  std::vector<int> first_, live_;
  std::vector<std::array<int, 8>> lane_;
  void Plan();
};

}  // namespace gridppo::nn
