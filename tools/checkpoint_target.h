// A front-end's "run directory or checkpoint file" argument -> the checkpoint it names (a run directory means its
// checkpoints/latest.safetensors), for eval, render and the Python binding alike.
#pragma once

#include <string>

namespace gridppo::tools {

struct CheckpointTarget {
  std::string checkpoint;  // the .safetensors file
  std::string run_dir;     // the run directory when one was given, else empty
};

// Throws std::runtime_error("no checkpoint at <path>") when the file does not exist.
CheckpointTarget ResolveCheckpoint(const std::string& target);

}  // namespace gridppo::tools
