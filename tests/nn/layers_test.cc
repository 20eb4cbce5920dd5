// Finite-difference gradient checks for Linear, Tanh, ReLU, an Mlp chain and the categorical head (ggml-style:
// one op description, checked for values and gradients).
#include <gtest/gtest.h>

#include <cmath>

#include "nn/activation.h"
#include "nn/categorical.h"
#include "nn/dense_forward.h"
#include "nn/linear.h"
#include "nn/mlp.h"
#include "test_util.h"

namespace gridppo::nn {
namespace {

using testing::ExpectGradientMatches;
using testing::RandomMatrix;

// The forward's packed copy of a layer (wt's column-major bytes are W's row-major rows).
std::vector<float> Packed(const Matrix& wt, const Vector& b) {
  const int in = static_cast<int>(wt.rows()), out = static_cast<int>(wt.cols());
  std::vector<float> p(PackedDenseSize(in, out));
  PackDense(wt.data(), b.data(), in, out, p.data());
  return p;
}

// L = sum(G .* f(x)) for a fixed random G: dL/df = G.
double Dot(const Matrix& a, const Matrix& g) { return (a.cast<double>().array() * g.cast<double>().array()).sum(); }

TEST(LinearTest, ForwardMatchesDefinition) {
  const Matrix wt = RandomMatrix(5, 3, 1), x = RandomMatrix(5, 4, 2);
  const Vector b = RandomMatrix(3, 1, 3);
  Matrix z(3, 4);
  LinearForward(Precision::kFloat32, Packed(wt, b).data(), x, z);
  // W = wt^T; z_oi = sum_k W_ok x_ki + b_o.
  for (int o = 0; o < 3; ++o) {
    for (int i = 0; i < 4; ++i) {
      double s = b[o];
      for (int k = 0; k < 5; ++k) s += static_cast<double>(wt(k, o)) * x(k, i);
      EXPECT_NEAR(z(o, i), s, 1e-5);
    }
  }
}

TEST(LinearTest, GradientsMatchFiniteDifferences) {
  Matrix wt = RandomMatrix(6, 4, 10), x = RandomMatrix(6, 5, 11);
  Vector b = RandomMatrix(4, 1, 12);
  const Matrix g = RandomMatrix(4, 5, 13);
  auto loss = [&]() {
    Matrix z(4, 5);
    LinearForward(Precision::kFloat32, Packed(wt, b).data(), x, z);
    return Dot(z, g);
  };
  Matrix gwt(6, 4), dx(6, 5);
  Vector gb(4);
  MatrixRef dx_ref(dx);
  LinearBackward(Precision::kFloat32, ConstMatrixMap(wt.data(), 6, 4), x, g, MatrixMap(gwt.data(), 6, 4),
                 VectorMap(gb.data(), 4), &dx_ref);
  ExpectGradientMatches(wt.data(), wt.size(), loss, gwt.data(), 1e-2f, 2e-4, 1e-3, "dW");
  ExpectGradientMatches(b.data(), b.size(), loss, gb.data(), 1e-2f, 2e-4, 1e-3, "db");
  ExpectGradientMatches(x.data(), x.size(), loss, dx.data(), 1e-2f, 2e-4, 1e-3, "dx");
}

void CheckActivation(Activation act) {
  Matrix z = RandomMatrix(7, 6, 20, 1.5f);
  if (act == Activation::kRelu) {  // keep every point away from the kink at 0
    for (Eigen::Index i = 0; i < z.size(); ++i) {
      if (std::fabs(z.data()[i]) < 0.1f) z.data()[i] = 0.5f;
    }
  }
  Vector zero = Vector::Zero(7);
  const Matrix g = RandomMatrix(7, 6, 21);
  auto forward = [&](const Matrix& in) {
    Matrix y = in;
    BiasActivationForward(act, ConstVectorMap(zero.data(), 7), y);
    return y;
  };
  const Matrix y = forward(z);
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const float expect = act == Activation::kTanh ? std::tanh(z.data()[i]) : std::max(z.data()[i], 0.0f);
    ASSERT_NEAR(y.data()[i], expect, 2e-7f * (1 + std::fabs(expect)));
  }
  Matrix dz = g;
  ActivationBackward(act, y, dz);
  ExpectGradientMatches(z.data(), z.size(), [&] { return Dot(forward(z), g); }, dz.data(), 1e-3f, 1e-3, 1e-3,
                        std::string(ToString(act)));
}

TEST(ActivationTest, TanhGradientMatchesFiniteDifferences) { CheckActivation(Activation::kTanh); }
TEST(ActivationTest, ReluGradientMatchesFiniteDifferences) { CheckActivation(Activation::kRelu); }

TEST(ActivationTest, BiasIsAddedPerRow) {
  Matrix z = Matrix::Zero(2, 3);
  Vector b(2);
  b << 1.0f, -2.0f;
  BiasActivationForward(Activation::kRelu, ConstVectorMap(b.data(), 2), z);
  EXPECT_EQ(z(0, 2), 1.0f);
  EXPECT_EQ(z(1, 1), 0.0f);
}

TEST(ActivationTest, NamesRoundTripAndBadNameIsRejected) {
  EXPECT_EQ(ParseActivation(ToString(Activation::kTanh)), Activation::kTanh);
  EXPECT_EQ(ParseActivation(ToString(Activation::kRelu)), Activation::kRelu);
  try {
    ParseActivation("gelu");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "activation must be one of tanh, relu (got 'gelu')");
  }
}

TEST(MlpTest, ChainGradientsMatchFiniteDifferences) {
  for (Activation act : {Activation::kTanh, Activation::kRelu}) {
    const int widths[] = {5, 4};
    // Offsets 3 and 16: the chain must honour its place in larger vectors.
    const Mlp mlp(6, widths, act, Precision::kFloat32, 3, 16);
    std::vector<float> params(mlp.param_end()), grads(mlp.param_end(), -7.0f), packed(mlp.packed_end());
    const Matrix init = RandomMatrix(static_cast<Eigen::Index>(params.size()), 1, 30, 0.7f);
    for (std::size_t i = 0; i < params.size(); ++i) params[i] = init(static_cast<Eigen::Index>(i), 0);
    Matrix x = RandomMatrix(6, 8, 31);
    const Matrix g = RandomMatrix(4, 8, 32);
    MlpWorkspace ws;
    ws.Reserve(mlp, 8);
    auto loss = [&]() {
      mlp.Pack(params.data(), packed.data());
      mlp.Forward(packed.data(), x, ws);
      return Dot(Matrix(mlp.Output(x, ws, 8)), g);
    };
    loss();
    Matrix dtop = g, dx(6, 8);
    MatrixRef dx_ref(dx);
    mlp.Backward(params.data(), x, ws, dtop, grads.data(), &dx_ref);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(grads[static_cast<std::size_t>(i)], -7.0f) << "outside the chain's slice";
    // ReLU: a perturbation of 1e-3 may cross a kink; with these seeds none does (the check would say so).
    ExpectGradientMatches(params.data() + 3, params.size() - 3, loss, grads.data() + 3, 1e-3f, 1e-3, 2e-3,
                          "mlp params");
    ExpectGradientMatches(x.data(), x.size(), loss, dx.data(), 1e-3f, 1e-3, 2e-3, "mlp dx");
  }
}

TEST(CategoricalTest, HeadGradientMatchesFiniteDifferences) {
  const int a = 7, b = 9;
  Matrix z = RandomMatrix(a, b, 40, 2.0f);
  std::vector<std::int32_t> actions(b);
  std::vector<float> c_lp(b), c_ent(b);
  for (int i = 0; i < b; ++i) {
    actions[static_cast<std::size_t>(i)] = (i * 3) % a;
    c_lp[static_cast<std::size_t>(i)] = 0.3f * static_cast<float>(i) - 1.0f;
    c_ent[static_cast<std::size_t>(i)] = 0.5f - 0.1f * static_cast<float>(i);
  }
  auto loss = [&]() {
    Matrix logp(a, b);
    LogSoftmax(z, logp);
    std::vector<float> lp(b), h(b);
    LogProb(logp, actions, lp);
    Entropy(logp, h);
    double s = 0;
    for (int i = 0; i < b; ++i) s += c_lp[static_cast<std::size_t>(i)] * lp[static_cast<std::size_t>(i)] +
                                      c_ent[static_cast<std::size_t>(i)] * h[static_cast<std::size_t>(i)];
    return s;
  };
  Matrix logp(a, b), dz(a, b);
  LogSoftmax(z, logp);
  CategoricalBackward(logp, actions, c_lp, c_ent, dz);
  ExpectGradientMatches(z.data(), z.size(), loss, dz.data(), 1e-3f, 1e-3, 1e-3, "dlogits");
}

}  // namespace
}  // namespace gridppo::nn
