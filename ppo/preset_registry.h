// Presets compiled into the library: ppo/presets/*.toml -> (CMake, ppo/preset_registry.cmake) -> generated .cc ->
// PresetSources(). No preset is looked up on disk at run time.
//
// Threading: immutable data; safe from any thread.
#pragma once

#include <span>
#include <string_view>

namespace gridppo::ppo {

struct PresetSource {
  std::string_view name;  // the file's stem: "phase1", "phase3-elliptical", ...
  std::string_view toml;  // the file's text, byte for byte
};

// Every embedded preset, sorted by name.
std::span<const PresetSource> PresetSources();
// nullptr when no preset has that name.
const PresetSource* FindPreset(std::string_view name);

}  // namespace gridppo::ppo
