// libFuzzer: arbitrary bytes -> a file -> CheckpointConfig and LoadCheckpoint into a small learner (safetensors
// header, tensor table, metadata TOML, every state tensor's dtype and shape). nn::CheckpointError and the config
// errors are the expected answers to bad input. Built with FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION, so the
// payload CRC is computed but not enforced: the fuzzer could never forge it, and the checks behind it matter.
//
// The learner's config must match the seed checkpoint that tools/fuzz writes (see kSmall below).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "nn/safetensors.h"
#include "ppo/checkpoint.h"
#include "ppo/config.h"
#include "ppo/learner.h"

namespace {
// Keep in sync with the --set list in tools/fuzz.
const std::vector<std::string> kSmall = {"env.view_size=3", "env.n_envs=2", "ppo.n_steps=8", "ppo.batch_size=16",
                                         "policy.pi=[4]", "policy.vf=[4]", "run.total_timesteps=64",
                                         "run.threads=1"};

gridppo::ppo::Learner& SmallLearner() {
  static gridppo::ppo::Learner* learner = new gridppo::ppo::Learner(gridppo::ppo::LoadConfig("phase1", {}, kSmall));
  return *learner;
}

const std::string& ScratchPath() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir ? dir : "/tmp") + "/gridppo-checkpoint-fuzz-" + std::to_string(::getpid()) +
           ".safetensors";
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gridppo;
  const std::string& path = ScratchPath();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) __builtin_trap();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) __builtin_trap();
  std::fclose(f);
  try {
    (void)ppo::CheckpointConfig(path);
  } catch (const nn::CheckpointError&) {
  } catch (const ppo::ConfigError&) {
  } catch (const ppo::ConfigFileError&) {
  }
  try {
    ppo::LoadCheckpoint(path, SmallLearner());
  } catch (const nn::CheckpointError&) {
  }
  return 0;
}
