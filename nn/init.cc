// Parameter initialization; see init.h.
#include "nn/init.h"

#include <Random123/philox.h>
#include <Random123/uniform.hpp>

#include <Eigen/QR>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace gridppo::nn {

std::string_view ToString(Init init) {
  switch (init) {
    case Init::kDefault: return "default";
    case Init::kOrthogonal: return "orthogonal";
  }
  return "?";
}

Init ParseInit(std::string_view name) {
  if (name == "default") return Init::kDefault;
  if (name == "orthogonal") return Init::kOrthogonal;
  throw std::invalid_argument("init must be one of default, orthogonal (got '" + std::string(name) + "')");
}

void InitStream::Refill() {
  using Philox = r123::Philox4x64;
  const Philox::key_type key = {{seed_, 0}};
  const Philox::ctr_type ctr = {{kInitDomainTag, layer_, block_++, 0}};
  Philox::ctr_type r = Philox()(ctr, key);
  for (int i = 0; i < 4; ++i) words_[i] = r.v[i];
  used_ = 0;
}

double InitStream::Uniform01() {
  // One 64-bit word -> 53 random bits -> a double in [0, 1).
  if (used_ > 3) Refill();
  return static_cast<double>(words_[used_++] >> 11) * 0x1.0p-53;
}

double InitStream::Normal() {
  const double u1 = 1.0 - Uniform01();  // (0, 1]: log is finite
  const double u2 = Uniform01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

void InitLinearDefault(MatrixMap wt, VectorMap b, InitStream& stream) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(wt.rows()));  // fan_in = in = rows of W^T
  // Row-major W order == column-major W^T order: draw in memory order.
  for (Eigen::Index i = 0; i < wt.size(); ++i) {
    wt.data()[i] = static_cast<float>(-bound + 2.0 * bound * stream.Uniform01());
  }
  for (Eigen::Index i = 0; i < b.size(); ++i) b[i] = static_cast<float>(-bound + 2.0 * bound * stream.Uniform01());
}

void InitLinearOrthogonal(MatrixMap wt, VectorMap b, double gain, InitStream& stream) {
  const Eigen::Index out = wt.cols(), in = wt.rows();
  Eigen::MatrixXd a(out, in);  // W's shape
  for (Eigen::Index r = 0; r < out; ++r) {
    for (Eigen::Index c = 0; c < in; ++c) a(r, c) = stream.Normal();
  }
  const bool transposed = out < in;
  Eigen::MatrixXd tall = transposed ? Eigen::MatrixXd(a.transpose()) : a;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(tall);
  const Eigen::Index m = tall.rows(), n = tall.cols();
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(m, n);  // thin Q [m x n]
  for (Eigen::Index j = 0; j < n; ++j) {
    if (qr.matrixQR()(j, j) < 0) q.col(j) = -q.col(j);  // sign(diag(R)) makes Q unique
  }
  // W = gain * (transposed ? Q^T : Q); we store W^T.
  if (transposed) {
    wt = (gain * q).cast<float>();
  } else {
    wt = (gain * q.transpose()).cast<float>();
  }
  b.setZero();
}

}  // namespace gridppo::nn
