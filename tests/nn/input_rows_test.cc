// InputRows: which rows it finds live (over several Observe calls, with -0 and NaN), its three moves against their
// definitions for dims and row sets that leave every chunk of 8 full, empty and partial, and the property it
// exists for: a dense layer run on the live rows gives the full layer's outputs and dL/dW^T bit for bit when the
// other rows are zero (+0 and -0 alike, negative weights included).
#include "nn/input_rows.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "nn/dense_backward.h"
#include "nn/dense_forward.h"
#include "test_util.h"

namespace gridppo::nn {
namespace {

using testing::RandomMatrix;
using testing::SameBits;

// A random subset of [0, dim) with probability `live` per row, ascending.
std::vector<int> RandomRows(int dim, double live, std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::bernoulli_distribution keep(live);
  std::vector<int> rows;
  for (int i = 0; i < dim; ++i) {
    if (keep(gen)) rows.push_back(i);
  }
  return rows;
}

// x [dim x n] random, with every row outside `rows` zero; the zeros alternate in sign.
Matrix ObsWithRows(int dim, int n, const std::vector<int>& rows, std::uint32_t seed) {
  Matrix x = RandomMatrix(dim, n, seed);
  std::vector<bool> live(static_cast<std::size_t>(dim), false);
  for (int r : rows) live[static_cast<std::size_t>(r)] = true;
  for (int i = 0; i < dim; ++i) {
    if (live[static_cast<std::size_t>(i)]) continue;
    for (int c = 0; c < n; ++c) x(i, c) = (i + c) % 2 == 0 ? 0.0f : -0.0f;
  }
  return x;
}

InputRows Found(const Matrix& x) {
  InputRows rows;
  rows.Reset(static_cast<int>(x.rows()));
  rows.Observe(x.data(), static_cast<std::size_t>(x.cols()));
  return rows;
}

TEST(InputRowsTest, ADefaultSetHasEveryRowLive) {
  const InputRows rows(5);
  EXPECT_TRUE(rows.all());
  EXPECT_EQ(std::vector<int>(rows.rows().begin(), rows.rows().end()), (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(InputRowsTest, ObserveFindsTheRowsWithANonzeroOverEveryCall) {
  Matrix x = Matrix::Zero(6, 3);
  x(1, 2) = -0.0f;                                      // a negative zero is a zero
  x(3, 0) = 1e-45f;                                     // the smallest subnormal is not
  x(5, 1) = std::numeric_limits<float>::quiet_NaN();   // neither is a NaN
  InputRows rows;
  rows.Reset(6);
  EXPECT_EQ(rows.count(), 0) << "no observation yet: no live row";
  rows.Observe(x.data(), 3);
  EXPECT_EQ(std::vector<int>(rows.rows().begin(), rows.rows().end()), (std::vector<int>{3, 5}));
  Matrix y = Matrix::Zero(6, 1);
  y(0, 0) = -2.0f;
  rows.Observe(y.data(), 1);
  EXPECT_EQ(std::vector<int>(rows.rows().begin(), rows.rows().end()), (std::vector<int>{0, 3, 5}));
  EXPECT_FALSE(rows.all());
  rows.Reset(6);
  rows.Observe(y.data(), 1);
  EXPECT_EQ(std::vector<int>(rows.rows().begin(), rows.rows().end()), (std::vector<int>{0}));
}

TEST(InputRowsTest, SelectCompactPackedAndExpandFollowTheirDefinitions) {
  for (const int dim : {1, 7, 8, 9, 16, 23, 147}) {
    for (const double live : {0.0, 0.3, 0.7, 1.0}) {
      const std::vector<int> want = RandomRows(dim, live, static_cast<std::uint32_t>(dim * 10 + live * 10));
      const int k = static_cast<int>(want.size());
      const Matrix x = ObsWithRows(dim, 4, want, 3);
      const InputRows rows = Found(x);
      ASSERT_EQ(std::vector<int>(rows.rows().begin(), rows.rows().end()), want) << dim;

      std::vector<float> selected(static_cast<std::size_t>(k));
      rows.Select(x.col(2).data(), selected.data());
      for (int j = 0; j < k; ++j) EXPECT_TRUE(SameBits(selected[static_cast<std::size_t>(j)], x(want[static_cast<std::size_t>(j)], 2)));

      for (const int out : {1, 7, 64}) {
        const Matrix w = RandomMatrix(dim, out, 5);  // W row-major [out, dim]
        const Matrix b = RandomMatrix(out, 1, 6);
        Matrix w_live(k, out);                       // W's live columns, row-major [out, k]
        for (int j = 0; j < k; ++j) w_live.row(j) = w.row(want[static_cast<std::size_t>(j)]);
        std::vector<float> packed(PackedDenseSize(dim, out)), expect(PackedDenseSize(k, out));
        PackDense(w.data(), b.data(), dim, out, packed.data());
        PackDense(w_live.data(), b.data(), k, out, expect.data());
        rows.CompactPacked(packed.data(), out);
        for (std::size_t i = 0; i < expect.size(); ++i) {
          ASSERT_TRUE(SameBits(packed[i], expect[i])) << "dim " << dim << " out " << out << " float " << i;
        }

        const Matrix compact = RandomMatrix(k, out, 7);
        const float sentinel = 12345.0f;
        std::vector<float> grad(static_cast<std::size_t>(dim) * out + 8, sentinel);
        rows.Expand(compact.data(), out, grad.data());
        for (int o = 0; o < out; ++o) {
          int j = 0;
          for (int i = 0; i < dim; ++i) {
            const float got = grad[static_cast<std::size_t>(o) * dim + i];
            const bool is_live = j < k && want[static_cast<std::size_t>(j)] == i;
            const float expect_value = is_live ? compact(j++, o) : 0.0f;
            ASSERT_TRUE(SameBits(got, expect_value)) << "dim " << dim << " row " << i << " column " << o;
          }
        }
        for (std::size_t i = static_cast<std::size_t>(dim) * out; i < grad.size(); ++i) {
          ASSERT_EQ(grad[i], sentinel) << "Expand wrote past the tensor";
        }
      }
    }
  }
}

// What the rows are for: the forward and dL/dW^T over the live rows are the full ones, bit for bit (dW only where
// the backward's order is fixed; Eigen's products pick their order by shape, so elsewhere to rounding).
TEST(InputRowsTest, ALayerOnTheLiveRowsIsTheFullLayerBitForBit) {
  for (const int dim : {9, 147}) {
    for (const int batch : {1, 6, 64, 67}) {
      const int out = 64;
      const std::vector<int> want = RandomRows(dim, 0.66, static_cast<std::uint32_t>(dim + batch));
      const Matrix x = ObsWithRows(dim, batch, want, 11);
      const InputRows rows = Found(x);
      const int k = rows.count();
      Matrix x_live(k, batch);
      for (int c = 0; c < batch; ++c) rows.Select(x.col(c).data(), x_live.col(c).data());
      const Matrix w = RandomMatrix(dim, out, 12), b = RandomMatrix(out, 1, 13);

      std::vector<float> full(PackedDenseSize(dim, out)), live(PackedDenseSize(dim, out));
      PackDense(w.data(), b.data(), dim, out, full.data());
      PackDense(w.data(), b.data(), dim, out, live.data());
      rows.CompactPacked(live.data(), out);
      Matrix z_full(out, batch), z_live(out, batch);
      DenseForward(full.data(), dim, out, x.data(), dim, batch, z_full.data(), out);
      DenseForward(live.data(), k, out, x_live.data(), k, batch, z_live.data(), out);
      for (Eigen::Index i = 0; i < z_full.size(); ++i) {
        ASSERT_TRUE(SameBits(z_full.data()[i], z_live.data()[i])) << dim << " x " << batch << ", output " << i;
      }

      const Matrix dz = RandomMatrix(out, batch, 14);
      Matrix g_full(dim, out), g_compact(k, out), g_live(dim, out);
      DenseGradWeight(x.data(), dim, dim, dz.data(), out, out, batch, g_full.data());
      DenseGradWeight(x_live.data(), k, k, dz.data(), out, out, batch, g_compact.data());
      rows.Expand(g_compact.data(), out, g_live.data());
      for (Eigen::Index i = 0; i < g_full.size(); ++i) {
        if (kDenseBackwardFixedOrder) {
          ASSERT_TRUE(SameBits(g_full.data()[i], g_live.data()[i])) << dim << " x " << batch << ", dW " << i;
        } else {
          ASSERT_NEAR(g_full.data()[i], g_live.data()[i], 1e-5f * (1 + std::fabs(g_full.data()[i])));
        }
      }
    }
  }
}

}  // namespace
}  // namespace gridppo::nn
