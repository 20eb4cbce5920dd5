// DenseForward and PackDense: every output bitwise equal to the element-by-element specification, for shapes that
// exercise every panel width (1-6 columns), 1-4 output vectors with a masked last one, output blocks past 64, and
// partial 16 x 16 transpose tiles; the packed layout itself, element by element.
#include "nn/dense_forward.h"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <vector>

#include "test_util.h"

namespace gridppo::nn {
namespace {

using testing::RandomMatrix;
using testing::SameBits;


TEST(DenseForwardTest, EveryOutputFollowsTheSpecifiedOrderBitwise) {
  for (int in : {1, 3, 15, 16, 17, 64, 147}) {
    for (int out : {1, 3, 4, 7, 16, 17, 33, 64, 65, 130}) {
      const Matrix w = RandomMatrix(in, out, static_cast<std::uint32_t>(in * 100 + out));  // W row-major [out, in]
      const Matrix b = RandomMatrix(out, 1, 7);
      std::vector<float> packed(PackedDenseSize(in, out));
      PackDense(w.data(), b.data(), in, out, packed.data());
      const int ldx = in + 5;  // a row block of a taller matrix
      const Matrix x = RandomMatrix(ldx, 14, 8);
      for (int batch : {1, 2, 3, 4, 5, 6, 7, 8, 11, 13, 14}) {
        Matrix z = Matrix::Constant(out + 2, batch, -7.0f);
        DenseForward(packed.data(), in, out, x.data(), ldx, batch, z.data(), out + 2);
        for (int c = 0; c < batch; ++c) {
          for (int o = 0; o < out; ++o) {
            const float want = DenseForwardReference(w.data() + o * in, b(o), in, x.data() + c * ldx);
            ASSERT_TRUE(SameBits(z(o, c), want))
                << "in " << in << " out " << out << " batch " << batch << " (" << o << ", " << c << "): " << z(o, c)
                << " vs " << want;
          }
          EXPECT_EQ(z(out, c), -7.0f) << "wrote past the output rows";
        }
      }
    }
  }
}

// One column skips its inputs that are +-0 (dense_forward.cc): the same bits as the same column in a batch, which
// runs every input, and as the specification, with a third of the inputs at +0 or -0, for 1-4 output vectors and
// blocks past 64, depths at and past one list of them (the panels then), and with NaN and infinite inputs, which
// are kept. The rows past the output must stay untouched.
TEST(DenseForwardTest, OneColumnSkippingZeroInputsGivesTheBatchsBits) {
  for (int in : {1, 15, 16, 17, 147, 363, 512, 513, 600}) {
    for (int out : {1, 7, 16, 17, 33, 64, 65, 130}) {
      const Matrix w = RandomMatrix(in, out, static_cast<std::uint32_t>(in * 31 + out));
      const Matrix b = RandomMatrix(out, 1, 9);
      std::vector<float> packed(PackedDenseSize(in, out));
      PackDense(w.data(), b.data(), in, out, packed.data());
      Matrix x = RandomMatrix(in, 6, 10);
      for (int k = 0; k < in; ++k) {
        if (k % 3 == 2) x.row(k).setZero();
        if (k % 9 == 5) x.row(k).setConstant(-0.0f);
      }
      x(in / 2, 3) = std::numeric_limits<float>::infinity();
      x(in - 1, 4) = std::numeric_limits<float>::quiet_NaN();
      x.col(5).setZero();
      Matrix batched(out, 6);
      DenseForward(packed.data(), in, out, x.data(), in, 6, batched.data(), out);
      for (int c = 0; c < 6; ++c) {
        std::vector<float> z(static_cast<std::size_t>(out) + 1, -7.0f);
        DenseForward(packed.data(), in, out, x.data() + c * in, in, 1, z.data(), out);
        for (int o = 0; o < out; ++o) {
          const float want = DenseForwardReference(w.data() + o * in, b(o), in, x.data() + c * in);
          ASSERT_TRUE(SameBits(z[o], batched(o, c)) && SameBits(z[o], want))
              << "in " << in << " out " << out << " column " << c << " output " << o << ": " << z[o] << " vs "
              << batched(o, c) << " in the batch, " << want << " by the specification";
        }
        EXPECT_EQ(z[out], -7.0f) << "wrote past the output rows";
      }
    }
  }
}

TEST(DenseForwardTest, MatchesTheProductToFloatRounding) {
  const Matrix wt = RandomMatrix(147, 64, 1);  // W^T [in x out] == W row-major
  const Matrix b = RandomMatrix(64, 1, 2);
  const Matrix x = RandomMatrix(147, 9, 3);
  std::vector<float> packed(PackedDenseSize(147, 64));
  PackDense(wt.data(), b.data(), 147, 64, packed.data());
  Matrix z(64, 9);
  DenseForward(packed.data(), 147, 64, x.data(), 147, 9, z.data(), 64);
  const Eigen::MatrixXd want =
      (wt.cast<double>().transpose() * x.cast<double>()).colwise() + b.cast<double>().col(0);
  EXPECT_LT((z.cast<double>() - want).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(DenseForwardTest, PackedLayoutIsTheTransposeThenTheBiasZeroPadded) {
  for (int in : {1, 16, 17, 147}) {
    for (int out : {1, 7, 16, 64, 65}) {
      const Matrix w = RandomMatrix(in, out, static_cast<std::uint32_t>(in + out));  // W row-major [out, in]
      const Matrix b = RandomMatrix(out, 1, 9);
      const int ldw = PaddedWidth(out);
      std::vector<float> packed(PackedDenseSize(in, out), std::numeric_limits<float>::quiet_NaN());
      PackDense(w.data(), b.data(), in, out, packed.data());
      for (int k = 0; k <= in; ++k) {
        for (int o = 0; o < ldw; ++o) {
          const float want = o >= out ? 0.0f : k < in ? w.data()[o * in + k] : b(o);
          ASSERT_TRUE(SameBits(packed[static_cast<std::size_t>(k * ldw + o)], want))
              << "in " << in << " out " << out << " row " << k << " col " << o;
        }
      }
    }
  }
}

// The panels run without per-load sanitizer checks (dense_panel_avx2.h); the once-per-call region check must still
// catch an input that is one float short.
TEST(DenseForwardTest, AddressSanitizerStillReportsAShortInput) {
#if defined(__SANITIZE_ADDRESS__)
  const int in = 17, out = 9, batch = 7;
  std::vector<float> packed(PackedDenseSize(in, out), 0.5f);
  std::vector<float> z(static_cast<std::size_t>(out) * batch);
  EXPECT_DEATH(
      {
        std::vector<float> x(static_cast<std::size_t>(in) * batch - 1, 1.0f);
        DenseForward(packed.data(), in, out, x.data(), in, batch, z.data(), out);
      },
      "heap-buffer-overflow");
#else
  GTEST_SKIP() << "only an AddressSanitizer build checks this";
#endif
}

TEST(DenseForwardTest, ReferenceIsTheBiasPlusTheDotProduct) {
  const float w[3] = {1.0f, 2.0f, -3.0f};
  const float x[3] = {0.5f, 0.25f, 1.0f};
  EXPECT_EQ(DenseForwardReference(w, 10.0f, 3, x), 0.5f + 0.5f - 3.0f + 10.0f);
}

}  // namespace
}  // namespace gridppo::nn
