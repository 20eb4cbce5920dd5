// Chain of Linear+activation layers; see mlp.h.
#include "nn/mlp.h"

#include <cassert>

#include "nn/linear.h"

namespace gridppo::nn {

void MlpWorkspace::Reserve(const Mlp& mlp, int max_batch) {
  if (max_batch <= capacity_ && static_cast<int>(h.size()) == mlp.num_layers()) return;
  h.resize(static_cast<std::size_t>(mlp.num_layers()));
  int widest = mlp.in_dim();
  for (int i = 0; i < mlp.num_layers(); ++i) {
    h[static_cast<std::size_t>(i)].resize(mlp.layer(i).out, max_batch);
    widest = std::max(widest, mlp.layer(i).out);
  }
  d0.resize(widest, max_batch);
  d1.resize(widest, max_batch);
  capacity_ = max_batch;
}

void MlpWorkspace::ReserveSkipping(const Mlp& mlp) {
  if (mlp.num_layers() > 0 && dw_live.size() == 0) dw_live.resize(mlp.in_dim(), mlp.layer(0).out);
}

Mlp::Mlp(int in_dim, std::span<const int> widths, Activation activation, Precision precision,
         std::size_t param_offset, std::size_t packed_offset)
    : in_dim_(in_dim), activation_(activation), precision_(precision) {
  std::size_t offset = param_offset;
  std::size_t packed = packed_offset;
  int prev = in_dim;
  for (int w : widths) {
    LinearSlot s;
    s.in = prev;
    s.out = w;
    s.w_offset = offset;
    offset += static_cast<std::size_t>(prev) * static_cast<std::size_t>(w);
    s.b_offset = offset;
    offset += static_cast<std::size_t>(w);
    s.packed_offset = packed;
    packed += PackedLinearSize(precision_, prev, w);
    layers_.push_back(s);
    prev = w;
  }
  param_end_ = offset;
  packed_end_ = packed;
}

void Mlp::Pack(const float* params, float* packed) const {
  for (const LinearSlot& s : layers_) {
    PackLinear(precision_, params + s.w_offset, params + s.b_offset, s.in, s.out, packed + s.packed_offset);
  }
}

void Mlp::Forward(const float* packed, const ConstMatrixRef& x, MlpWorkspace& ws, InputForm form) const {
  const Eigen::Index batch = x.cols();
  assert(ws.capacity() >= batch && static_cast<int>(ws.h.size()) == num_layers());
  assert(form == InputForm::kFloats || num_layers() > 0);
  for (int i = 0; i < num_layers(); ++i) {
    const LinearSlot& s = layers_[static_cast<std::size_t>(i)];
    auto out = ws.h[static_cast<std::size_t>(i)].leftCols(batch);
    if (i == 0) {
      LinearForward(precision_, packed + s.packed_offset, x, out, form);
    } else {
      LinearForward(precision_, packed + s.packed_offset, ws.h[static_cast<std::size_t>(i - 1)].leftCols(batch), out);
    }
    ActivationForward(activation_, out);  // h = f(W h_prev + b)
  }
}

void Mlp::Backward(const float* params, const ConstMatrixRef& x, MlpWorkspace& ws, MatrixRef dh_top, float* grads,
                   MatrixRef* dx, const InputRows* rows, InputForm form) const {
  const Eigen::Index batch = x.cols();
  if (layers_.empty()) {
    if (dx != nullptr) *dx = dh_top;
    return;
  }
  assert(dh_top.outerStride() == dh_top.rows());
  // dz lives in dh_top for the top layer, then alternates between the two scratch buffers (a Map is re-pointed
  // with placement new, the way Eigen documents it).
  MatrixMap dz(dh_top.data(), dh_top.rows(), batch);
  float* scratch[2] = {ws.d0.data(), ws.d1.data()};
  int next = 0;
  for (int i = num_layers() - 1; i >= 0; --i) {
    const LinearSlot& s = layers_[static_cast<std::size_t>(i)];
    ActivationBackward(activation_, ws.h[static_cast<std::size_t>(i)].leftCols(batch), dz);  // dL/dz = dL/dh * f'(z)
    if (i > 0) {
      MatrixMap dprev(scratch[next], s.in, batch);
      MatrixRef dprev_ref(dprev);
      LinearBackward(precision_, WeightT(params, s), ws.h[static_cast<std::size_t>(i - 1)].leftCols(batch), dz,
                     WeightT(grads, s), Bias(grads, s), &dprev_ref);
      new (&dz) MatrixMap(scratch[next], s.in, batch);
      next ^= 1;
    } else if (rows != nullptr) {
      assert(dx == nullptr && form == InputForm::kFloats && x.rows() == rows->count() && rows->dim() == s.in);
      MatrixMap live(ws.dw_live.data(), rows->count(), s.out);
      LinearBackward(precision_, WeightT(params, s), x, dz, live, Bias(grads, s), nullptr);
      rows->Expand(live.data(), s.out, grads + s.w_offset);
    } else {
      LinearBackward(precision_, WeightT(params, s), x, dz, WeightT(grads, s), Bias(grads, s), dx, form);
    }
  }
}

ConstMatrixRef Mlp::Output(const ConstMatrixRef& x, const MlpWorkspace& ws, int batch) const {
  if (layers_.empty()) return x;
  return ws.h.back().leftCols(batch);
}

}  // namespace gridppo::nn
