// Precision names and the run-time CPU check; see precision.h.
#include "nn/precision.h"

#include <cpuid.h>

#include <atomic>
#include <stdexcept>

namespace gridppo::nn {
namespace {

std::atomic<int> g_override{-1};  // -1: ask the CPU; 0 / 1: the test seam's answer

}  // namespace

std::string_view ToString(Precision precision) {
  switch (precision) {
    case Precision::kFloat32: return "float32";
    case Precision::kBf16: return "bf16";
  }
  return "?";
}

Precision ParsePrecision(std::string_view name) {
  if (name == "float32") return Precision::kFloat32;
  if (name == "bf16") return Precision::kBf16;
  throw std::invalid_argument("nn.precision must be one of float32, bf16 (got '" + std::string(name) + "')");
}

bool CpuHasBf16() {
  const int forced = g_override.load(std::memory_order_relaxed);
  if (forced >= 0) return forced != 0;
  // The kernels use vdpbf16ps / vcvtne2ps2bf16 (AVX512_BF16) and a 16-bit permute (AVX512BW).
  static const bool has = __builtin_cpu_supports("avx512bf16") && __builtin_cpu_supports("avx512bw");
  return has;
}

Precision FasterPrecision(bool has_bf16, bool amd, unsigned family) {
  return has_bf16 && amd && (family == 0x19 || family == 0x1A) ? Precision::kBf16 : Precision::kFloat32;
}

Precision FasterPrecision() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (__get_cpuid(0, &eax, &ebx, &ecx, &edx) == 0) return Precision::kFloat32;
  const bool amd = ebx == 0x68747541u && edx == 0x69746e65u && ecx == 0x444d4163u;  // "AuthenticAMD"
  if (__get_cpuid(1, &eax, &ebx, &ecx, &edx) == 0) return Precision::kFloat32;
  const unsigned base = (eax >> 8) & 0xFu;  // the displayed family: base, plus the extended field when base is 0xF
  const unsigned family = base == 0xFu ? base + ((eax >> 20) & 0xFFu) : base;
  return FasterPrecision(CpuHasBf16(), amd, family);
}

void CheckPrecisionSupported(Precision precision) {
  if (precision == Precision::kBf16 && !CpuHasBf16()) {
    throw std::invalid_argument(
        "nn.precision = \"bf16\" needs the CPU feature AVX512_BF16 (vdpbf16ps), which this CPU lacks; use "
        "nn.precision = \"float32\"");
  }
}

ScopedCpuBf16Override::ScopedCpuBf16Override(bool has) : previous_(g_override.exchange(has ? 1 : 0)) {}
ScopedCpuBf16Override::~ScopedCpuBf16Override() { g_override.store(previous_); }

}  // namespace gridppo::nn
