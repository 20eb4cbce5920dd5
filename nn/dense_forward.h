// The forward product of one dense layer in a fixed per-element order: W [out, in] row-major, b [out], x [in x B]
// column-major -> z = W x + b [out x B] column-major.
//
// Why a kernel of our own: a sample's logits and value must be bitwise identical whether it goes through the
// rollout's Infer (batch 1, or env blocks of any width) or the update's Forward (minibatches of 64, 512, gathered
// from anywhere): the first minibatch of every update must see ratio == 1 exactly. A GEMM library picks its
// accumulation order by shape (GEMV for one column, packed panels, edge kernels), so the same column's sums round
// differently in different batches. Here every z[o, c] is computed by the same sequence of float operations
// whatever the batch, the column's position or the tile it falls in:
//   1. 16 lane sums s_l = sum over chunks j = 0, 1, .. (ascending) of W[o, 16 j + l] * x[16 j + l, c], one FMA per
//      term, starting from +0; lanes past `in` contribute fma(0, 0, s) (both operands are masked to zero);
//   2. the lanes are added by halving: l + (l + 8), then + 4, + 2, + 1 (the tree of _mm512_reduce_add_ps);
//   3. z = sum + b[o].
// The row-major W (PyTorch's layout) and the column-major x are both contiguous along k, so batch 1 needs no
// packing and no padding; larger batches run 4x4 output tiles whose 16 lane sums are reduced together by a
// transposing shuffle tree that performs, per output, exactly the additions of step 2.
// Stateless; safe from any thread.
#pragma once
#include <cstddef>

namespace gridppo::nn {

// z[o + c * ldz] = b[o] + sum_k w[o * in + k] * x[k + c * ldx] for o < out, c < batch, in the order above.
void DenseForward(const float* w, const float* b, int in, int out, const float* x, std::ptrdiff_t ldx, int batch,
                  float* z, std::ptrdiff_t ldz);

// The same value for one output, computed element by element in plain C++ (std::fma and the same tree): the
// specification DenseForward is tested against.
float DenseForwardReference(const float* w_row, float b, int in, const float* x_col);

}  // namespace gridppo::nn
