// An ActorCritic's flat vector <-> safetensors tensors named as in SB3 (see actor_critic.h for the names).
// With a prefix the same layout stores other flat vectors of that shape (e.g. "adam.exp_avg." + name), so a
// learner checkpoint is one file: params, Adam moments and its own extra tensors.
// Stateless; safe from any thread.
#pragma once
#include <map>
#include <span>
#include <string>
#include <vector>

#include "nn/actor_critic.h"
#include "nn/safetensors.h"

namespace gridppo::nn {

// One TensorToWrite per tensor of net's layout, reading values from `flat` (num_params floats, kept alive by the
// caller until written).
std::vector<TensorToWrite> LayoutTensors(const ActorCritic& net, std::span<const float> flat,
                                         const std::string& prefix = "");

// Fills `flat` from the file; every tensor must exist as F32 with exactly the layout's shape, else CheckpointError
// "<path>: tensor 'action_net.weight' has shape [5, 64] but [7, 64] was expected".
void ReadLayoutTensors(const SafetensorsFile& file, const ActorCritic& net, std::span<float> flat,
                       const std::string& prefix = "");

// The network's parameters alone, with __metadata__.config = ToJson(net.config()) plus `metadata`.
void SaveParameters(const std::string& path, const ActorCritic& net,
                    const std::map<std::string, std::string>& metadata = {});
// Loads into net.params(). Validates the file, then shapes; net is untouched if anything is wrong.
void LoadParameters(const std::string& path, ActorCritic& net);

}  // namespace gridppo::nn
