// Element-wise activations: pre-activation z -> y = f(z) in place, and dL/dy -> dL/dz from the saved outputs y.
#pragma once
#include <string_view>

#include "nn/network_choices.h"
#include "nn/types.h"

namespace gridppo::nn {

// "tanh" / "relu" (the names SB3 configs use, lower case).
std::string_view ToString(Activation activation);
// Throws std::invalid_argument: `activation must be one of tanh, relu (got 'x')`.
Activation ParseActivation(std::string_view name);

// y = f(z + b) for every column, in place; fusing the bias into the activation pass touches z only once.
void BiasActivationForward(Activation activation, const ConstVectorMap& bias, MatrixRef z);

// y = f(z) in place.
void ActivationForward(Activation activation, MatrixRef z);

// dz = dy * f'(z), with f' written in terms of the saved output y (so z need not be kept):
//   tanh: f'(z) = 1 - y^2      relu: f'(z) = [y > 0]   (torch's relu backward also uses y > 0, i.e. 0 at z = 0)
void ActivationBackward(Activation activation, const ConstMatrixRef& y, MatrixRef dy);

}  // namespace gridppo::nn
