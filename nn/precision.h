// The arithmetic of a network's products (nn.precision): "float32" (the default, SB3's) or "bf16", where every
// forward and backward product rounds its two inputs to bf16 and accumulates in float32 (vdpbf16ps,
// dense_bf16.h). Parameters, Adam, activations and losses stay float32 either way.
//
// bf16 needs the CPU feature AVX512_BF16. The kernels are compiled for it with a target attribute whatever the
// build's -march, so the check is at run time: a config that asks for bf16 on a CPU without it is refused (no
// silent fallback to float32, which would make a run's numbers depend on the machine).
// Thread-safe: every function may be called from any thread.
#pragma once
#include <string>
#include <string_view>

#include "nn/network_choices.h"

namespace gridppo::nn {

// "float32" / "bf16".
std::string_view ToString(Precision precision);
// Throws std::invalid_argument: `nn.precision must be one of float32, bf16 (got 'x')`.
Precision ParsePrecision(std::string_view name);

// Whether this CPU runs the bf16 kernels (AVX512_BF16 and AVX512BW), asked of cpuid once.
bool CpuHasBf16();
// The precision that trains faster on a CPU, for `reproduce --precision auto`: bf16 only where the CPU has
// AVX512_BF16 and issues a 512-bit vdpbf16ps (two multiply-adds per lane) as often as a 512-bit float32 FMA, so that
// a bf16 dot product does twice an FMA's work per cycle. Measured on AMD's family 0x19 (Zen 4: one 512-bit FMA per
// cycle, as a half-rate pair; Zen 3 of the same family lacks AVX-512) and 0x1A (Zen 5: two FMAs and two vdpbf16ps
// per cycle; bench/precision_benchmark.cc). Intel's Xeons with AVX512_BF16 issue two 512-bit FMAs per cycle
// but one vdpbf16ps, so bf16 gains nothing there and its conversions make it slower (README, "bf16 arithmetic");
// other CPUs are unmeasured and get float32, SB3's arithmetic. A function of cpuid alone, so the same machine
// always makes the same choice.
Precision FasterPrecision(bool has_bf16, bool amd, unsigned family);
// The same for this CPU (CpuHasBf16 and its cpuid vendor and family).
Precision FasterPrecision();
// Throws std::invalid_argument naming the key, the value and the missing feature when `precision` cannot run here:
// `nn.precision = "bf16" needs the CPU feature AVX512_BF16 (vdpbf16ps), which this CPU lacks; use nn.precision =
// "float32"`.
void CheckPrecisionSupported(Precision precision);

// Test seam: while one is alive, CpuHasBf16() answers `has` instead of the CPU. For tests only; create and destroy
// it on the test's thread while no other thread asks.
class ScopedCpuBf16Override {
 public:
  explicit ScopedCpuBf16Override(bool has);
  ~ScopedCpuBf16Override();
  ScopedCpuBf16Override(const ScopedCpuBf16Override&) = delete;
  ScopedCpuBf16Override& operator=(const ScopedCpuBf16Override&) = delete;

 private:
  int previous_;
};

}  // namespace gridppo::nn
