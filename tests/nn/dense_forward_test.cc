// DenseForward: every output bitwise equal to the element-by-element specification, for shapes that exercise the
// 4x4 tiles, the 16-row single-column tiles, the single-output edges and the masked k tail, at any column offset.
#include "nn/dense_forward.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "test_util.h"

namespace gridppo::nn {
namespace {

using testing::RandomMatrix;

bool SameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(DenseForwardTest, EveryOutputFollowsTheSpecifiedOrderBitwise) {
  for (int in : {1, 3, 15, 16, 17, 64, 147}) {
    for (int out : {1, 3, 4, 7, 16, 17, 33, 64}) {
      const Matrix w = RandomMatrix(in, out, static_cast<std::uint32_t>(in * 100 + out));  // W row-major [out, in]
      const Matrix b = RandomMatrix(out, 1, 7);
      const int ldx = in + 5;  // a row block of a taller matrix
      const Matrix x = RandomMatrix(ldx, 11, 8);
      for (int batch : {1, 2, 3, 4, 5, 8, 11}) {
        Matrix z = Matrix::Constant(out + 2, batch, -7.0f);
        DenseForward(w.data(), b.data(), in, out, x.data(), ldx, batch, z.data(), out + 2);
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

TEST(DenseForwardTest, MatchesTheProductToFloatRounding) {
  const Matrix wt = RandomMatrix(147, 64, 1);  // W^T [in x out] == W row-major
  const Matrix b = RandomMatrix(64, 1, 2);
  const Matrix x = RandomMatrix(147, 9, 3);
  Matrix z(64, 9);
  DenseForward(wt.data(), b.data(), 147, 64, x.data(), 147, 9, z.data(), 64);
  const Eigen::MatrixXd want =
      (wt.cast<double>().transpose() * x.cast<double>()).colwise() + b.cast<double>().col(0);
  EXPECT_LT((z.cast<double>() - want).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(DenseForwardTest, ReferenceIsTheBiasPlusTheDotProduct) {
  const float w[3] = {1.0f, 2.0f, -3.0f};
  const float x[3] = {0.5f, 0.25f, 1.0f};
  EXPECT_EQ(DenseForwardReference(w, 10.0f, 3, x), 0.5f + 0.5f - 3.0f + 10.0f);
}

}  // namespace
}  // namespace gridppo::nn
