// libFuzzer: arbitrary bytes -> ApplyToml (the config parser) -> Validate; an accepted config must survive
// ToToml -> ApplyToml unchanged. ConfigError / ConfigFileError are the expected answers to bad input.
#include <cstddef>
#include <cstdint>
#include <string>

#include "ppo/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gridppo::ppo;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Config cfg;
  try {
    ApplyToml(cfg, text, "fuzz.toml");
    Validate(cfg);
  } catch (const ConfigError&) {
    return 0;
  } catch (const ConfigFileError&) {
    return 0;
  }
  Config back;
  ApplyToml(back, ToToml(cfg), "round trip");  // must not throw: ToToml writes only valid values
  if (!SameValues(cfg, back)) __builtin_trap();
  return 0;
}
