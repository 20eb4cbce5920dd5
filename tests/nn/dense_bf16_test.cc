// The bf16 products (dense_bf16.h): forward, dL/dW^T and dL/dx against the exact products of the bf16-rounded inputs
// (the kernels may differ from them only by float32 summation error) and against float32 (within bf16's bound);
// round-to-nearest-even on ties; the forward's per-column result bitwise the same whatever the batch around it.
// Needs a CPU with AVX512_BF16: elsewhere the kernels cannot run and these tests say so (the refusal path that
// such a CPU takes is tested in actor_critic_test through the CPU seam).
#include "nn/dense_bf16.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "nn/precision.h"
#include "test_util.h"

namespace gridppo::nn {
namespace {

using testing::RandomMatrix;
using testing::SameBits;

#define REQUIRE_BF16() \
  if (!CpuHasBf16()) GTEST_SKIP() << "this CPU lacks AVX512_BF16: the bf16 kernels cannot run here"


std::uint32_t Bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

constexpr double kU = 1.0 / 256;  // bf16's unit roundoff, 2^-8

// One output of a product of n terms a_i b_i: `got` must be within float32 summation error (n + 2) 2^-24 sum|.| of
// the exact sum of the bf16-rounded terms, and within (2u + u^2 + (n + 2) 2^-24) sum |a b| of the exact float32 one.
struct Term {
  double rounded = 0, exact = 0, abs_rounded = 0, abs_exact = 0;
  void Add(float a, float b) {
    const double ra = RoundToBf16(a), rb = RoundToBf16(b);
    rounded += ra * rb;
    exact += static_cast<double>(a) * b;
    abs_rounded += std::abs(ra * rb);
    abs_exact += std::abs(static_cast<double>(a) * b);
  }
};
void ExpectWithin(float got, const Term& t, double bias, int n, const std::string& where) {
  const double sum_err = (n + 2) * std::ldexp(1.0, -24) * (t.abs_rounded + std::abs(bias)) + 1e-30;
  ASSERT_LE(std::abs(got - (t.rounded + bias)), sum_err) << where << ": not the sum of the bf16-rounded terms";
  const double bf16_err = (2 * kU + kU * kU) * t.abs_exact + sum_err;
  ASSERT_LE(std::abs(got - (t.exact + bias)), bf16_err) << where << ": outside bf16's bound from float32";
}

TEST(DenseBf16Test, RoundsToNearestEven) {
  REQUIRE_BF16();
  // bf16 steps by 2^-7 at 1: 1 + 2^-8 is a tie between 1 (even) and 1 + 2^-7 (odd), 1 + 3 2^-8 one between
  // 1 + 2^-7 (odd) and 1 + 2^-6 (even); 1 + 2^-8 + 2^-16 is just past the first tie.
  const float cases[][2] = {{1.0f + 0x1p-8f, 1.0f}, {1.0f + 3 * 0x1p-8f, 1.0f + 0x1p-6f},
                            {1.0f + 0x1p-8f + 0x1p-16f, 1.0f + 0x1p-7f}, {-(1.0f + 3 * 0x1p-8f), -(1.0f + 0x1p-6f)}};
  const float w = 1.0f, b = 0.0f;
  std::vector<float> packed(PackedDenseBf16Size(1, 1));
  PackDenseBf16(&w, &b, 1, 1, packed.data());
  for (const auto& c : cases) {
    EXPECT_EQ(RoundToBf16(c[0]), c[1]) << c[0];
    float z = 0;
    DenseForwardBf16(packed.data(), 1, 1, &c[0], 1, 1, &z, 1);  // 1 * bf16(x) + 0: the kernel's own rounding
    EXPECT_EQ(z, c[1]) << c[0];
  }
}

TEST(DenseBf16Test, ForwardIsTheBf16ProductWithinItsBound) {
  REQUIRE_BF16();
  for (int in : {1, 2, 3, 17, 32, 33, 64, 147}) {
    for (int out : {1, 7, 16, 17, 64, 65, 130}) {
      const Matrix w = RandomMatrix(in, out, static_cast<std::uint32_t>(in * 100 + out));  // W row-major [out, in]
      const Matrix b = RandomMatrix(out, 1, 7);
      std::vector<float> packed(PackedDenseBf16Size(in, out));
      PackDenseBf16(w.data(), b.data(), in, out, packed.data());
      const int ldx = in + 3;
      const Matrix x = RandomMatrix(ldx, 13, 8);
      for (int batch : {1, 5, 6, 7, 13}) {
        Matrix z = Matrix::Constant(out + 2, batch, -7.0f);
        DenseForwardBf16(packed.data(), in, out, x.data(), ldx, batch, z.data(), out + 2);
        for (int c = 0; c < batch; ++c) {
          for (int o = 0; o < out; ++o) {
            Term t;
            for (int k = 0; k < in; ++k) t.Add(w(k, o), x(k, c));
            ExpectWithin(z(o, c), t, b(o), in,
                         "in " + std::to_string(in) + " out " + std::to_string(out) + " (" + std::to_string(o) +
                             ", " + std::to_string(c) + ")");
          }
          EXPECT_EQ(z(out, c), -7.0f) << "wrote past the output rows";
        }
      }
    }
  }
}

TEST(DenseBf16Test, ForwardColumnDoesNotDependOnTheBatch) {
  REQUIRE_BF16();
  const int in = 147, out = 64;
  const Matrix w = RandomMatrix(in, out, 21), b = RandomMatrix(out, 1, 22);
  std::vector<float> packed(PackedDenseBf16Size(in, out));
  PackDenseBf16(w.data(), b.data(), in, out, packed.data());
  const Matrix x = RandomMatrix(in, 64, 23);
  Matrix alone(out, 64);
  for (int c = 0; c < 64; ++c) {
    DenseForwardBf16(packed.data(), in, out, x.col(c).data(), in, 1, alone.col(c).data(), out);
  }
  // Every batch width and start: panels of 6, remainders 1-5, a column at every position in its panel.
  for (int start : {0, 1, 5}) {
    for (int batch : {2, 3, 6, 7, 11, 59}) {
      Matrix z(out, batch);
      DenseForwardBf16(packed.data(), in, out, x.col(start).data(), in, batch, z.data(), out);
      for (int c = 0; c < batch; ++c) {
        for (int o = 0; o < out; ++o) {
          ASSERT_TRUE(SameBits(z(o, c), alone(o, start + c))) << "start " << start << " batch " << batch;
        }
      }
    }
  }
}

TEST(DenseBf16Test, GradientProductsAreTheBf16ProductsWithinTheirBound) {
  REQUIRE_BF16();
  for (int in : {1, 3, 17, 64, 147}) {
    for (int out : {1, 7, 16, 33, 64}) {
      for (int batch : {1, 2, 7, 64, 65}) {
        const std::string shape =
            "in " + std::to_string(in) + " out " + std::to_string(out) + " batch " + std::to_string(batch);
        const Matrix w = RandomMatrix(in, out, static_cast<std::uint32_t>(in + 7 * out));  // W^T [in x out]
        const int ldx = in + 2, lddz = out + 1;
        const Matrix x = RandomMatrix(ldx, batch, 31), dz = RandomMatrix(lddz, batch, 32, 0.1f);
        Matrix gwt = Matrix::Constant(in, out, 9.0f);
        DenseGradWeightBf16(x.data(), ldx, in, dz.data(), lddz, out, batch, gwt.data());
        for (int o = 0; o < out; ++o) {
          for (int k = 0; k < in; ++k) {
            Term t;
            for (int c = 0; c < batch; ++c) t.Add(x(k, c), dz(o, c));
            ExpectWithin(gwt(k, o), t, 0.0, batch, "dW " + shape);
          }
        }
        Matrix dx = Matrix::Constant(in + 1, batch, 9.0f);
        DenseGradInputBf16(w.data(), in, out, dz.data(), lddz, batch, dx.data(), in + 1);
        for (int c = 0; c < batch; ++c) {
          for (int k = 0; k < in; ++k) {
            Term t;
            for (int o = 0; o < out; ++o) t.Add(w(k, o), dz(o, c));
            ExpectWithin(dx(k, c), t, 0.0, out, "dX " + shape);
          }
          EXPECT_EQ(dx(in, c), 9.0f) << "wrote past the rows of dx";
        }
      }
    }
  }
}

// The packed bf16 layer (PackDenseBf16) is the layout dense_bf16.h states: row p, word o holds bf16 W[o, 2p] in its
// low half and W[o, 2p+1] in its high half, zero past `out` and past `in`; then b over PaddedWidth(out), zero past
// `out`.
TEST(DenseBf16Test, PackedLayerIsTheDocumentedLayout) {
  REQUIRE_BF16();
  for (int in : {1, 2, 15, 16, 17, 33, 147}) {
    for (int out : {1, 7, 16, 17, 64, 65}) {
      const Matrix w = RandomMatrix(out, in, static_cast<std::uint32_t>(in * 7 + out));  // row-major [out, in]
      const Vector b = RandomMatrix(out, 1, 3);
      const int ldw = PaddedWidth(out), npairs = PairedRows(in);
      std::vector<float> packed(PackedDenseBf16Size(in, out), std::nanf(""));
      PackDenseBf16(w.data(), b.data(), in, out, packed.data());
      const auto weight = [&](int o, int k) { return o < out && k < in ? RoundToBf16(w.data()[o * in + k]) : 0.0f; };
      for (int p = 0; p < npairs; ++p) {
        for (int o = 0; o < ldw; ++o) {
          const std::uint32_t want = (Bits(weight(o, 2 * p)) >> 16) | (Bits(weight(o, 2 * p + 1)) & 0xFFFF0000u);
          ASSERT_EQ(Bits(packed[p * ldw + o]), want) << "in " << in << " out " << out << " pair " << p << " o " << o;
        }
      }
      for (int o = 0; o < ldw; ++o) {
        ASSERT_EQ(Bits(packed[npairs * ldw + o]), Bits(o < out ? b[o] : 0.0f)) << "bias " << o;
      }
    }
  }
}

// Pair words (ConvertToPairWords) hold each input's bf16 rounding, paired in order, zero past the rows; the
// products on them give the products on the floats bit for bit, with odd and even depths and batches, and column
// strides wider than the pairs.
TEST(DenseBf16Test, ProductsOnPairWordsAreTheProductsOnTheFloats) {
  REQUIRE_BF16();
  for (int in : {1, 2, 17, 32, 33, 147}) {
    for (int batch : {1, 2, 7, 64, 65}) {
      const std::string shape = "in " + std::to_string(in) + " batch " + std::to_string(batch);
      const int ldx = in + 3, words = PairedRows(in), ldw = words + 2;
      const Matrix x = RandomMatrix(ldx, batch, static_cast<std::uint32_t>(in * 100 + batch));
      // One column more than the batch: a product that read past its columns would meet NaN there.
      Matrix xw = Matrix::Constant(ldw, batch + 1, 9.0f);
      ConvertToPairWords(x.data(), ldx, in, batch, xw.data(), ldw);
      for (int c = 0; c < batch; ++c) {
        for (int p = 0; p < ldw; ++p) {
          const float lo = 2 * p < in ? RoundToBf16(x(2 * p, c)) : 0.0f;
          const float hi = 2 * p + 1 < in ? RoundToBf16(x(2 * p + 1, c)) : 0.0f;
          ASSERT_EQ(Bits(xw(p, c)), (Bits(lo) >> 16) | (Bits(hi) & 0xFFFF0000u)) << shape << " word " << p;
        }
      }
      EXPECT_EQ(xw(0, batch), 9.0f) << "wrote past the columns";
      // The products read the words alone: NaN in the padding words and past the batch changes nothing.
      xw.bottomRows(ldw - words).setConstant(std::nanf(""));
      xw.col(batch).setConstant(std::nanf(""));
      for (int out : {1, 16, 33, 64}) {
        const std::string where = shape + " out " + std::to_string(out);
        const Matrix w = RandomMatrix(out, in, static_cast<std::uint32_t>(out + 3));  // row-major [out, in]
        const Vector b = RandomMatrix(out, 1, 4);
        std::vector<float> packed(PackedDenseBf16Size(in, out));
        PackDenseBf16(w.data(), b.data(), in, out, packed.data());
        Matrix z(out, batch), zw(out, batch);
        DenseForwardBf16(packed.data(), in, out, x.data(), ldx, batch, z.data(), out);
        DenseForwardBf16Paired(packed.data(), in, out, xw.data(), ldw, batch, zw.data(), out);
        for (Eigen::Index i = 0; i < z.size(); ++i) ASSERT_TRUE(SameBits(z(i), zw(i))) << "forward " << where;

        const Matrix dz = RandomMatrix(out, batch, 5, 0.1f);
        Matrix g(in, out), gw(in, out);
        DenseGradWeightBf16(x.data(), ldx, in, dz.data(), out, out, batch, g.data());
        DenseGradWeightBf16Paired(xw.data(), ldw, in, dz.data(), out, out, batch, gw.data());
        for (Eigen::Index i = 0; i < g.size(); ++i) ASSERT_TRUE(SameBits(g(i), gw(i))) << "dW " << where;
      }
    }
  }
}

}  // namespace
}  // namespace gridppo::nn
