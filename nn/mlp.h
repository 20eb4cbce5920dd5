// A chain of Linear+activation layers built from a list of widths: x [in x B] -> h_1 -> ... -> h_k [out x B].
//
// An Mlp owns no numbers: it knows where each layer's W^T and b sit inside a flat parameter vector, and where its
// packed copy (dense_forward.h) sits inside a flat packed vector (offsets), so the same Mlp runs on the learner's
// live parameters or on any published snapshot of them. Forward reads the packed vector, Backward the parameters. Activations are kept
// in an MlpWorkspace (one per thread) whose buffers are sized once for a maximum batch.
#pragma once
#include <cstddef>
#include <span>
#include <vector>

#include "nn/activation.h"
#include "nn/input_rows.h"
#include "nn/linear.h"
#include "nn/types.h"

namespace gridppo::nn {

// Where one Linear layer's tensors live in the flat vector (W^T [in x out] == PyTorch W [out, in], then b [out]),
// and where its PackDense copy lives in the packed vector.
struct LinearSlot {
  int in = 0;
  int out = 0;
  std::size_t w_offset = 0;
  std::size_t b_offset = 0;
  std::size_t packed_offset = 0;
};

class Mlp;

// Per-thread buffers: h[i] is layer i's post-activation output [width_i x capacity]; d0/d1 hold dL/dh while
// walking backwards; dw_live the first layer's dL/dW^T over the live input rows, when Backward skips rows (sized by
// ReserveSkipping, for training workspaces only). Reserve() allocates; afterwards batches up to capacity()
// allocate nothing.
class MlpWorkspace {
 public:
  void Reserve(const Mlp& mlp, int max_batch);
  void ReserveSkipping(const Mlp& mlp);
  int capacity() const { return capacity_; }
  std::vector<Matrix> h;
  Matrix d0, d1;
  Matrix dw_live;

 private:
  int capacity_ = 0;
};

class Mlp {
 public:
  Mlp() = default;
  // widths: hidden widths h_1..h_k (may be empty: the chain is then the identity). param_offset: where the first
  // layer's weight starts in the flat vector; layers follow as W_1, b_1, W_2, b_2, ... packed_offset: the same in
  // the packed vector (one PackedLinearSize block per layer, in `precision`'s layout).
  Mlp(int in_dim, std::span<const int> widths, Activation activation, Precision precision, std::size_t param_offset,
      std::size_t packed_offset);

  int in_dim() const { return in_dim_; }
  int out_dim() const { return layers_.empty() ? in_dim_ : layers_.back().out; }
  int num_layers() const { return static_cast<int>(layers_.size()); }
  const LinearSlot& layer(int i) const { return layers_[static_cast<std::size_t>(i)]; }
  Activation activation() const { return activation_; }
  Precision precision() const { return precision_; }
  std::size_t param_end() const { return param_end_; }
  std::size_t packed_end() const { return packed_end_; }

  // Writes every layer's packed copy of `params` into `packed`.
  void Pack(const float* params, float* packed) const;
  // ws.h[i].leftCols(B) = f(W_i h_{i-1} + b_i), h_0 = x, from the packed vector. Requires ws reserved for >= B
  // columns. x may hold only the live rows of the input (InputRows) when the first layer's packed block was
  // compacted to them (InputRows::CompactPacked): its rows are the product's depth. With kBf16Pairs, x holds the
  // input in pair words (dense_bf16.h: PairedRows(in_dim()) per column) and the chain has layers.
  void Forward(const float* packed, const ConstMatrixRef& x, MlpWorkspace& ws,
               InputForm form = InputForm::kFloats) const;

  // Backward from dL/dh_k (`dh_top`, [out_dim x B], overwritten as scratch). Overwrites this chain's slice of
  // `grads`. If dx is non-null it receives dL/dx (skipped otherwise: the first layer's input is the observation,
  // whose gradient nobody needs, and W_1^T dz is the second-largest product of the pass).
  // With `rows` (non-null, dx null), x holds only rows->rows() of the input, as in Forward: the first layer's
  // dL/dW^T is computed over them and spread to its full tensor by InputRows::Expand. `form` is Forward's (dx null
  // with kBf16Pairs).
  void Backward(const float* params, const ConstMatrixRef& x, MlpWorkspace& ws, MatrixRef dh_top, float* grads,
                MatrixRef* dx, const InputRows* rows = nullptr, InputForm form = InputForm::kFloats) const;

  // Output of the chain after Forward (x itself if the chain is empty).
  ConstMatrixRef Output(const ConstMatrixRef& x, const MlpWorkspace& ws, int batch) const;

 private:
  int in_dim_ = 0;
  Activation activation_ = Activation::kTanh;
  Precision precision_ = Precision::kFloat32;
  std::vector<LinearSlot> layers_;
  std::size_t param_end_ = 0;
  std::size_t packed_end_ = 0;
};

// Maps of one layer's tensors inside a flat vector.
inline ConstMatrixMap WeightT(const float* flat, const LinearSlot& s) {
  return ConstMatrixMap(flat + s.w_offset, s.in, s.out);
}
inline ConstVectorMap Bias(const float* flat, const LinearSlot& s) { return ConstVectorMap(flat + s.b_offset, s.out); }
inline MatrixMap WeightT(float* flat, const LinearSlot& s) { return MatrixMap(flat + s.w_offset, s.in, s.out); }
inline VectorMap Bias(float* flat, const LinearSlot& s) { return VectorMap(flat + s.b_offset, s.out); }

}  // namespace gridppo::nn
