// Parameter initialization: (seed, tensor index) -> counter-based random stream -> W, b in the flat vector.
//
// Random numbers come from Random123 Philox4x64-10 with key {seed, 0} and counter {kInitDomainTag, layer index,
// block, 0} (gridppo's shared convention: the tag is the nn entry of engine/rng_domains.h, repeated here because
// nn does not depend on engine). The domain tag keeps these streams disjoint from every other Philox user that
// shares the seed (e.g. action sampling); the layer index (0, 1, ... in parameter order) makes each layer's draw
// independent of the others, so the result is fixed by (seed, config) alone.
#pragma once
#include <cstdint>
#include <string_view>

#include "nn/network_choices.h"
#include "nn/types.h"

namespace gridppo::nn {

// "default" / "orthogonal".
std::string_view ToString(Init init);
// Throws std::invalid_argument: `init must be one of default, orthogonal (got 'x')`.
Init ParseInit(std::string_view name);

inline constexpr std::uint64_t kInitDomainTag = 4;  // == engine::kRngNnInit

// Counter-based uniform/normal stream for one tensor.
class InitStream {
 public:
  InitStream(std::uint64_t seed, std::uint64_t layer_index) : seed_(seed), layer_(layer_index) {}
  double Uniform01();  // [0, 1)
  double Normal();     // N(0, 1), Box-Muller

 private:
  void Refill();
  std::uint64_t seed_;
  std::uint64_t layer_;
  std::uint64_t block_ = 0;
  std::uint64_t words_[4] = {0, 0, 0, 0};
  int used_ = 4;
};

// PyTorch nn.Linear.reset_parameters: kaiming_uniform(a = sqrt(5)) gives bound = sqrt(3) * sqrt(2 / (1 + 5)) /
// sqrt(fan_in) = 1 / sqrt(fan_in); W and b are both U(-1/sqrt(fan_in), 1/sqrt(fan_in)), fan_in = in.
// wt is W^T [in x out] (see linear.h).
void InitLinearDefault(MatrixMap wt, VectorMap b, InitStream& stream);

// torch.nn.init.orthogonal_(W, gain) then b = 0: A ~ N(0,1) of W's shape [out, in], transposed if out < in so it
// is tall; A = QR (Householder, in double); Q *= sign(diag(R)); transpose back; W = gain * Q. Hence all singular
// values of W equal gain (W W^T = gain^2 I if out <= in, W^T W = gain^2 I otherwise).
void InitLinearOrthogonal(MatrixMap wt, VectorMap b, double gain, InitStream& stream);

}  // namespace gridppo::nn
