// Looks presets up in the table that the build generates from ppo/presets/*.toml.
#include "ppo/preset_registry.h"

#include <cstddef>

namespace gridppo::ppo {

namespace internal {
// Defined in the generated preset_data.cc, sorted by name.
extern const PresetSource kPresetSources[];
extern const std::size_t kNumPresetSources;
}  // namespace internal

std::span<const PresetSource> PresetSources() {
  return {internal::kPresetSources, internal::kNumPresetSources};
}

const PresetSource* FindPreset(std::string_view name) {
  for (const PresetSource& preset : PresetSources()) {
    if (preset.name == name) return &preset;
  }
  return nullptr;
}

}  // namespace gridppo::ppo
