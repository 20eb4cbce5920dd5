// The bf16 products of one dense layer (nn.precision = "bf16"): inputs rounded float32 -> bf16 to nearest even
// (vcvtne2ps2bf16), products summed in float32 by vdpbf16ps, two k at a time:
//   forward   z = W x + b                  [out x B]    W from the packed copy (PackDenseBf16)
//   backward  dL/dW^T = x dz^T             [in x out]   sums over the batch
//             dL/dx   = W^T dz             [in x B]
//
// Where the conversions happen: W is converted once per parameter version (PackDenseBf16 in ActorCritic::Pack for
// the forward; once per Backward, i.e. per optimizer step, for W^T dz), every activation once per product, and the
// training obs once per update (ConvertToPairWords, below; the products then take the words as they are). Each
// product then runs the register-blocked panel of dense_forward.h on 32-bit words that hold a pair of bf16, so
// one vdpbf16ps does the work of two FMAs.
//
// Batch independence, as in dense_forward.h: every output z[o, c] of the forward is one chain over its own column,
//   s = +0; for p = 0, 1, .., ceil(in / 2) - 1: s = dpbf16(s, (W[o, 2p], W[o, 2p+1]), (x[2p, c], x[2p+1, c]));
//   z = s + b[o]
// (an odd `in` pairs its last k with a zero), whatever the batch, the column's position or its panel. So Infer and
// Forward agree bitwise in bf16 too, and the first minibatch of an update sees ratio == 1.
//
// Accuracy: rounding an input to bf16 (an 8-bit significand, unit roundoff u = 2^-8) moves it by at most 2^-8 of
// itself, so each product w x moves by at most (2u + u^2) |w x| ~ 2^-7 |w x|, and the float32 sums add at most
// ~n 2^-24 sum |w x| over their n terms: |z - z_exact| <= (2^-7 + n 2^-24) sum_k |w x|.
//
// Only for a CPU with AVX512_BF16 (CpuHasBf16(), precision.h); the kernels carry their own target attribute, so
// the rest of the build needs no -march for it. Stateless apart from per-thread scratch for the converted inputs
// (grown to the largest product the thread has run, then reused): safe from any thread.
#pragma once
#include <cstddef>

#include "nn/dense_forward.h"

namespace gridppo::nn {

// Packed bf16 layer: ceil(in / 2) rows of PaddedWidth(out) 32-bit words (row p, word o = bf16 W[o, 2p] in the low
// half, W[o, 2p+1] in the high half; zero past `out` and past `in`), then b [PaddedWidth(out)] in float32.
// Measured in floats, like the float32 layout, so that both share one packed vector type.
constexpr std::size_t PackedDenseBf16Size(int in, int out) {
  return static_cast<std::size_t>((in + 1) / 2 + 1) * static_cast<std::size_t>(PaddedWidth(out));
}

// w: PyTorch's row-major [out, in]; b: [out]; packed: PackedDenseBf16Size(in, out) floats, fully overwritten.
void PackDenseBf16(const float* w, const float* b, int in, int out, float* packed);

// z[o + c * ldz] = b[o] + sum_k bf16(W[o, k]) * bf16(x[k + c * ldx]) in the order above, o < out, c < batch.
void DenseForwardBf16(const float* packed, int in, int out, const float* x, std::ptrdiff_t ldx, int batch, float* z,
                      std::ptrdiff_t ldz);

// dz [out x batch] (column stride lddz), x [in x batch] (stride ldx):
//   grad_wt[k + o * in] = sum_c bf16(x[k, c]) * bf16(dz[o, c])   (dL/dW^T, column-major [in x out], overwritten)
void DenseGradWeightBf16(const float* x, std::ptrdiff_t ldx, int in, const float* dz, std::ptrdiff_t lddz, int out,
                         int batch, float* grad_wt);
// w: row-major [out, in] (the flat parameters). dx[k + c * lddx] = sum_o bf16(W[o, k]) * bf16(dz[o, c]).
void DenseGradInputBf16(const float* w, int in, int out, const float* dz, std::ptrdiff_t lddz, int batch, float* dx,
                        std::ptrdiff_t lddx);

// Pair words held in float storage: an input column already rounded and paired, word p = (bf16 x[2p], bf16 x[2p+1])
// in its low and high halves (zero past `rows`), PairedRows(rows) words per column, each in one float's 4 bytes.
// The training passes take their obs in this form when the learner has converted them once per update
// (ActorCritic::SetPairedObs): the minibatch gather then copies half the bytes, and neither the forward nor dW
// converts the obs again, with the same bits (the rounding is the same per element, wherever it happens). These
// floats are only ever copied bitwise (memcpy, std::copy) and read back as words, never computed on.
constexpr int PairedRows(int rows) { return (rows + 1) / 2; }
// x [rows x cols] (column stride ldx) -> words [ldw x cols], ldw >= PairedRows(rows), zero past PairedRows(rows).
void ConvertToPairWords(const float* x, std::ptrdiff_t ldx, int rows, int cols, float* words, std::ptrdiff_t ldw);
// DenseForwardBf16 and DenseGradWeightBf16 on an input in pair words (xw: PairedRows(in) words per column, column
// stride ldxw): the same bits as on the floats it was converted from.
void DenseForwardBf16Paired(const float* packed, int in, int out, const float* xw, std::ptrdiff_t ldxw, int batch,
                            float* z, std::ptrdiff_t ldz);
void DenseGradWeightBf16Paired(const float* xw, std::ptrdiff_t ldxw, int in, const float* dz, std::ptrdiff_t lddz,
                               int out, int batch, float* grad_wt);

// The bf16 value nearest to f (ties to even), widened back to float: the rounding the kernels apply to their inputs,
// element by element in plain C++, for the tests' reference products.
float RoundToBf16(float f);

}  // namespace gridppo::nn
