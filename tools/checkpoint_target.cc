// ResolveCheckpoint: a directory is a run directory; anything else must be the checkpoint file itself.
#include "tools/checkpoint_target.h"

#include <fmt/format.h>

#include <filesystem>
#include <stdexcept>

namespace gridppo::tools {

CheckpointTarget ResolveCheckpoint(const std::string& target) {
  namespace fs = std::filesystem;
  CheckpointTarget t{target, ""};
  if (fs::is_directory(target)) {
    t.run_dir = target;
    t.checkpoint = (fs::path(target) / "checkpoints" / "latest.safetensors").string();
  }
  if (!fs::exists(t.checkpoint)) throw std::runtime_error(fmt::format("no checkpoint at {}", t.checkpoint));
  return t;
}

}  // namespace gridppo::tools
