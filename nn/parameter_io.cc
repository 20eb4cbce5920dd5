// ActorCritic parameters <-> safetensors; see parameter_io.h.
#include "nn/parameter_io.h"

#include <algorithm>

namespace gridppo::nn {

std::vector<TensorToWrite> LayoutTensors(const ActorCritic& net, std::span<const float> flat,
                                         const std::string& prefix) {
  std::vector<TensorToWrite> out;
  for (const TensorSlot& t : net.tensors()) {
    out.push_back(TensorToWrite::Of<float>(prefix + t.name, t.shape, flat.subspan(t.offset, t.size)));
  }
  return out;
}

void ReadLayoutTensors(const SafetensorsFile& file, const ActorCritic& net, std::span<float> flat,
                       const std::string& prefix) {
  // Check every tensor before copying any, so a bad file leaves `flat` as it was.
  for (const TensorSlot& t : net.tensors()) (void)file.Get<float>(prefix + t.name, &t.shape);
  for (const TensorSlot& t : net.tensors()) file.CopyTo<float>(prefix + t.name, t.shape, flat.data() + t.offset);
}

void SaveParameters(const std::string& path, const ActorCritic& net,
                    const std::map<std::string, std::string>& metadata) {
  std::map<std::string, std::string> meta = metadata;
  meta["config"] = ToJson(net.config());
  WriteSafetensors(path, LayoutTensors(net, net.params()), meta);
}

void LoadParameters(const std::string& path, ActorCritic& net) {
  const SafetensorsFile file = SafetensorsFile::Read(path);
  ReadLayoutTensors(file, net, net.params());
}

}  // namespace gridppo::nn
