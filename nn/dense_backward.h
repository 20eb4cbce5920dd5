// The two backward products of one dense layer in float32: dz = dL/dz [out x B] and the layer's input x [in x B]
// (both column-major) -> dL/dW^T = x dz^T [in x out] and dL/dx = W^T dz [in x B].
//
// Where the CPU has AVX2 and FMA (or AVX-512), both run the forward's register-blocked panels (dense_panel_avx2.h,
// dense_panel_avx512.h), one chain per element in a fixed order:
//   dL/dW^T[i, o] = +0, then fma(x[i, b], dz[o, b], .) for b = 0, 1, .., B - 1
//   dL/dx[i, b]   = +0, then fma(W[o, i], dz[o, b], .) for o = 0, 1, .., out - 1
// The order does not depend on the vector width, so AVX2 and AVX-512 hosts give these products the same bits.
// Eigen's GEMM, which packs both operands on every call, ran these shapes at 50-60 GFLOP/s on an AVX2 CPU where the
// panels, which need no packing, ran the forward at 85 (README, "CPUs without AVX-512"); with AVX-512 the panels
// are faster than Eigen's 16-wide GEMM too (bench/dense_backward_benchmark.cc). Without AVX2 they are Eigen's
// products, in its own order, chunked by kBatchChunk. Either way the result depends on the shapes only, never on
// the thread count.
// Stateless; safe from any thread.
#pragma once
#include <cstddef>

namespace gridppo::nn {

// True where the products follow the fixed order above (AVX-512, or AVX2 + FMA).
#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
inline constexpr bool kDenseBackwardFixedOrder = true;
#else
inline constexpr bool kDenseBackwardFixedOrder = false;
#endif

// On the Eigen path the products over the batch run in chunks of this many columns. Eigen's GEMM takes its packing
// buffers from the stack only while they stay under EIGEN_STACK_ALLOCATION_LIMIT (128 KB); chunks of 128 samples
// keep every buffer of a 147->64 layer under it, so large batches allocate nothing. (Also keeps each chunk in L2.)
inline constexpr std::ptrdiff_t kBatchChunk = 128;

// grad_wt [in x out] (column-major, ld = in: W's row-major bytes) = x dz^T, overwritten; zero for batch 0.
void DenseGradWeight(const float* x, std::ptrdiff_t ldx, int in, const float* dz, std::ptrdiff_t lddz, int out,
                     int batch, float* grad_wt);

// dx [in x B] (ld = lddx) = W^T dz, overwritten; w is W row-major [out, in], i.e. W^T column-major [in x out].
void DenseGradInput(const float* w, int in, int out, const float* dz, std::ptrdiff_t lddz, int batch, float* dx,
                    std::ptrdiff_t lddx);

// The fixed order's element, in plain C++ (std::fma): what the panel path is tested against. a and b are the two
// factors' sequences, `stride_a` / `stride_b` floats apart, n terms.
float DenseBackwardReference(const float* a, std::ptrdiff_t stride_a, const float* b, std::ptrdiff_t stride_b, int n);

}  // namespace gridppo::nn
