// One fully connected layer over a batch: x [in x B] -> z = W x + b [out x B], and its backward.
//
// Storage: W lives in the flat parameter vector in PyTorch's row-major [out, in] order. Those same bytes read
// column-major are W^T [in x out], so the backward takes `wt` = W^T as an [in x out] map; no copy, and the flat
// vector stays byte-compatible with SB3's policy.parameters(). The forward reads a packed copy instead (see
// dense_forward.h for why), made once per parameter version.
//
// Precision (precision.h): float32 runs the products as above; bf16 runs all three (forward, dW, dX) through
// dense_bf16.h, whose packed layout is its own, so packing and sizing go through the two functions below.
#pragma once
#include <cstddef>

#include "nn/network_choices.h"
#include "nn/types.h"

namespace gridppo::nn {

// How a layer's input x is held: floats, or (bf16 only) pair words, PairedRows(in) per column (dense_bf16.h), the
// form the training passes can take the obs in. A layer on pair words computes what it would on the floats they
// came from, bit for bit; its dL/dx is never asked for (the obs have no gradient).
enum class InputForm { kFloats, kBf16Pairs };

// Floats of one layer's packed copy, and the packing itself (PackDense or PackDenseBf16). w: row-major [out, in].
std::size_t PackedLinearSize(Precision precision, int in, int out);
void PackLinear(Precision precision, const float* w, const float* b, int in, int out, float* packed);

// z = W x + b, by DenseForward (dense_forward.h) from the layer's packed copy (PackDense of W and b): every
// column's result is bitwise the same whatever the batch it is computed in, which is what lets the rollout's
// batch-1 inference and the update's minibatches agree exactly (in bf16 too, by DenseForwardBf16). in = x.rows()
// (with kBf16Pairs x.rows() is PairedRows(in), which is all the forward needs), out = z.rows().
void LinearForward(Precision precision, const float* packed, const ConstMatrixRef& x, MatrixRef z,
                   InputForm form = InputForm::kFloats);

// Given dz = dL/dz [out x B] (already including any 1/B of a mean loss):
//   dL/dW   = dz * x^T        stored transposed: dL/dW^T = x * dz^T   [in x out]   (overwrites grad_wt)
//   dL/db   = sum_cols(dz)                                             [out]        (overwrites grad_b)
//   dL/dx   = W^T * dz                                                 [in x B]     (only if dx != nullptr)
// The two products are DenseGradWeight / DenseGradInput (dense_backward.h) in float32, DenseGradWeightBf16 /
// DenseGradInputBf16 in bf16; dL/db stays a float32 sum. in = grad_wt.rows(); x holds PairedRows(in) pair words per
// column with kBf16Pairs (dx null).
void LinearBackward(Precision precision, const ConstMatrixMap& wt, const ConstMatrixRef& x, const ConstMatrixRef& dz,
                    MatrixMap grad_wt, VectorMap grad_b, MatrixRef* dx, InputForm form = InputForm::kFloats);

}  // namespace gridppo::nn
