// DenseGradWeight and DenseGradInput: where they run the fixed order (AVX2 or AVX-512), every element bitwise
// equal to its fma chain, for shapes that exercise every panel width (1-6 columns; with AVX2 a last single column
// over 1-8 vectors, with AVX-512 row blocks of 1-4 vectors), whole and masked row vectors and strided operands; on
// every path, the products to float rounding, nothing written past the result, and a zero gradient for an empty
// batch.
#include "nn/dense_backward.h"

#include <gtest/gtest.h>

#include <vector>

#include "test_util.h"

namespace gridppo::nn {
namespace {

using testing::RandomMatrix;
using testing::SameBits;

TEST(DenseBackwardTest, EveryElementFollowsTheFixedOrderBitwise) {
  if (!kDenseBackwardFixedOrder) GTEST_SKIP() << "this build runs Eigen's products (dense_backward.h)";
  for (int in : {1, 3, 8, 9, 15, 16, 17, 40, 63, 64, 65, 147}) {
    for (int out : {1, 3, 6, 7, 8, 13, 64}) {
      const int ldx = in + 3, lddz = out + 2, lddx = in + 4;  // row blocks of taller matrices
      const Matrix x = RandomMatrix(ldx, 14, static_cast<std::uint32_t>(in * 100 + out));
      const Matrix dz = RandomMatrix(lddz, 14, 5);
      const Matrix w = RandomMatrix(in, out, 6);  // W row-major [out, in]
      for (int batch : {1, 2, 5, 6, 7, 13, 14}) {
        Matrix gwt(in, out);
        DenseGradWeight(x.data(), ldx, in, dz.data(), lddz, out, batch, gwt.data());
        for (int o = 0; o < out; ++o) {
          for (int i = 0; i < in; ++i) {
            const float want = DenseBackwardReference(x.data() + i, ldx, dz.data() + o, lddz, batch);
            ASSERT_TRUE(SameBits(gwt(i, o), want))
                << "dW: in " << in << " out " << out << " batch " << batch << " (" << i << ", " << o << ")";
          }
        }
        Matrix dx = Matrix::Constant(lddx, batch, -7.0f);
        DenseGradInput(w.data(), in, out, dz.data(), lddz, batch, dx.data(), lddx);
        for (int b = 0; b < batch; ++b) {
          for (int i = 0; i < in; ++i) {
            const float want = DenseBackwardReference(w.data() + i, in, dz.data() + b * lddz, 1, out);
            ASSERT_TRUE(SameBits(dx(i, b), want))
                << "dx: in " << in << " out " << out << " batch " << batch << " (" << i << ", " << b << ")";
          }
          EXPECT_EQ(dx(in, b), -7.0f) << "wrote past the rows of dx";
        }
      }
    }
  }
}

TEST(DenseBackwardTest, MatchesTheProductsToFloatRounding) {
  for (int batch : {32, 64, 300}) {  // 300: past one Eigen chunk (kBatchChunk)
    const Matrix x = RandomMatrix(147, batch, 1);
    const Matrix dz = RandomMatrix(64, batch, 2);
    const Matrix w = RandomMatrix(147, 64, 3);  // W^T [in x out] == W row-major
    Matrix gwt(147, 64), dx(147, batch);
    DenseGradWeight(x.data(), 147, 147, dz.data(), 64, 64, batch, gwt.data());
    DenseGradInput(w.data(), 147, 64, dz.data(), 64, batch, dx.data(), 147);
    const Eigen::MatrixXd want_gwt = x.cast<double>() * dz.cast<double>().transpose();
    const Eigen::MatrixXd want_dx = w.cast<double>() * dz.cast<double>();
    EXPECT_LT((gwt.cast<double>() - want_gwt).cwiseAbs().maxCoeff(), 1e-5 * batch) << "batch " << batch;
    EXPECT_LT((dx.cast<double>() - want_dx).cwiseAbs().maxCoeff(), 1e-4) << "batch " << batch;
  }
}

TEST(DenseBackwardTest, AnEmptyBatchGivesAZeroWeightGradient) {
  const Matrix x = RandomMatrix(17, 1, 1), dz = RandomMatrix(7, 1, 2);
  Matrix gwt = Matrix::Constant(17, 7, 3.0f);
  DenseGradWeight(x.data(), 17, 17, dz.data(), 7, 7, 0, gwt.data());
  EXPECT_EQ(gwt.cwiseAbs().maxCoeff(), 0.0f);
}

// The panels run without per-load sanitizer checks (dense_panel_avx2.h); the once-per-call region check must still
// catch an input that is one float short (the last element of x's last column, which the masked load of the last
// row vector reads unchecked).
TEST(DenseBackwardTest, AddressSanitizerStillReportsAShortInput) {
#if defined(__SANITIZE_ADDRESS__)
  const int in = 17, out = 9, batch = 7;
  std::vector<float> dz(static_cast<std::size_t>(out) * batch, 0.5f);
  std::vector<float> gwt(static_cast<std::size_t>(in) * out);
  EXPECT_DEATH(
      {
        std::vector<float> x(static_cast<std::size_t>(in) * batch - 1, 1.0f);
        DenseGradWeight(x.data(), in, in, dz.data(), out, out, batch, gwt.data());
      },
      "heap-buffer-overflow");
#else
  GTEST_SKIP() << "only an AddressSanitizer build checks this";
#endif
}

}  // namespace
}  // namespace gridppo::nn
