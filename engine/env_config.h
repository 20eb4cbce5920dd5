// Env parameters: plain data, validated once, then read by the step kernels.
#pragma once
namespace gridppo::engine {
struct EnvConfig {
  int size = 10;
};
}  // namespace gridppo::engine
