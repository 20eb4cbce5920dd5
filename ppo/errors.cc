// ClassifyError: the typed classes first (they derive from the generic ones), then the standard roots.
#include "ppo/errors.h"

#include <new>
#include <stdexcept>

#include "engine/env_config.h"
#include "engine/trace.h"
#include "nn/atomic_file.h"
#include "nn/safetensors.h"
#include "nn/user_file.h"
#include "ppo/config.h"
#include "ppo/trainer.h"

namespace gridppo::ppo {

namespace {
template <typename T>
bool Is(const std::exception& e) {
  return dynamic_cast<const T*>(&e) != nullptr;
}
}  // namespace

ErrorKind ClassifyError(const std::exception& e) {
  if (Is<NonFiniteError>(e)) return ErrorKind::kNonFinite;
  if (Is<nn::FileWriteError>(e) || Is<CheckpointWriteError>(e)) return ErrorKind::kWrite;
  if (Is<ConfigFileError>(e) || Is<nn::CheckpointError>(e) || Is<engine::TraceError>(e) || Is<nn::FileReadError>(e)) {
    return ErrorKind::kFile;
  }
  if (Is<std::invalid_argument>(e)) return ErrorKind::kInput;  // ConfigError and EnvConfigError among them
  if (Is<std::runtime_error>(e)) return ErrorKind::kRuntime;
  // The machine's or the user's limit, not a bug: the input or the config asked for more memory than there is.
  if (Is<std::bad_alloc>(e)) return ErrorKind::kMemory;
  return ErrorKind::kInternal;
}

int ExitCodeFor(ErrorKind kind) { return kind == ErrorKind::kInternal ? 70 : 2; }

const char* ErrorLabel(ErrorKind kind) { return kind == ErrorKind::kInternal ? "internal error" : "error"; }

}  // namespace gridppo::ppo
