// The choices a network config names, apart from the code that implements them: hidden activation and weight init.
// Light on purpose (no Eigen), so that configs elsewhere (ppo/config.h) can use nn's enums instead of mirrors.
#pragma once

namespace gridppo::nn {

enum class Activation { kTanh, kRelu };         // nn/activation.h
enum class Init { kDefault, kOrthogonal };      // nn/init.h: torch's Linear default, SB3's orthogonal

}  // namespace gridppo::nn
