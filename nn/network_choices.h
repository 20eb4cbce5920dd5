// The choices a network config names, apart from the code that implements them: hidden activation, weight init and
// the arithmetic of the products.
// Light on purpose (no Eigen), so that configs elsewhere (ppo/config.h) can use nn's enums instead of mirrors.
#pragma once

namespace gridppo::nn {

enum class Activation { kTanh, kRelu };         // nn/activation.h
enum class Init { kDefault, kOrthogonal };      // nn/init.h: torch's Linear default, SB3's orthogonal
enum class Precision { kFloat32, kBf16 };       // nn/precision.h: the products' inputs in float32 or bf16

}  // namespace gridppo::nn
