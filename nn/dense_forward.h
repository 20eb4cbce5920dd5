// The forward product of one dense layer in a fixed per-element order: packed W and b (PackDense), x [in x B]
// column-major -> z = W x + b [out x B] column-major.
//
// Why a kernel of our own: a sample's logits and value must be bitwise identical whether it goes through the
// rollout's Infer (batch 1, or env blocks of any width) or the update's Forward (minibatches of 64, 512, gathered
// from anywhere): the first minibatch of every update must see ratio == 1 exactly. A GEMM library picks its
// accumulation order by shape (GEMV for one column, packed panels, edge kernels), so the same column's sums round
// differently in different batches. Here every z[o, c] is one chain of float operations whatever the batch, the
// column's position or the panel it falls in:
//   s = +0; for k = 0, 1, .., in - 1 (ascending): s = fma(W[o, k], x[k, c], s);  z = s + b[o].
// That is the order of an outer-product GEMM micro-kernel (each step one FMA per output, the outputs of a column
// side by side in a vector), so it also runs at GEMM speed: no horizontal reductions, W streamed once per panel of
// columns. It needs W's columns contiguous, i.e. W transposed from PyTorch's row-major [out, in]: PackDense does that
// once per parameter version (ActorCritic::Pack), not once per call.
// Paths: AVX-512 (16 outputs per vector), AVX2 + FMA (8 per vector, as on CPUs without AVX-512) and portable C++;
// all three give the same bits, since the order above fixes each output. With AVX-512, one column (batch 1, in <=
// 512) whose x has zeros runs each chain over the nonzero x[k] only: with finite weights a skipped term adds +-0 to a
// chain that is not -0, so the bits are the same (the argument and its one corner, a sign of zero when every
// product underflows, are in input_rows.h).
// Stateless; safe from any thread.
#pragma once
#include <cstddef>

namespace gridppo::nn {

// Outputs are padded to whole 16-float vectors so that every row of the packed W is a run of aligned-width loads.
constexpr int PaddedWidth(int out) { return (out + 15) / 16 * 16; }
// Packed layer: W^T [in][PaddedWidth(out)] (row k = W[., k], zeros past `out`), then b [PaddedWidth(out)].
constexpr std::size_t PackedDenseSize(int in, int out) {
  return static_cast<std::size_t>(in + 1) * static_cast<std::size_t>(PaddedWidth(out));
}

// w: PyTorch's row-major [out, in]; b: [out]; packed: PackedDenseSize(in, out) floats, fully overwritten.
void PackDense(const float* w, const float* b, int in, int out, float* packed);

// z[o + c * ldz] = b[o] + sum_k W[o, k] * x[k + c * ldx] for o < out, c < batch, in the order above. Rows of z
// past `out` are not touched.
void DenseForward(const float* packed, int in, int out, const float* x, std::ptrdiff_t ldx, int batch, float* z,
                  std::ptrdiff_t ldz);

// The same value for one output, computed element by element in plain C++ (std::fma, ascending k): the
// specification DenseForward is tested against. w_row: row o of the row-major W.
float DenseForwardReference(const float* w_row, float b, int in, const float* x_col);

}  // namespace gridppo::nn
