// The user-error family, in one place: every exception a front-end can see -> one ErrorKind -> the CLI's exit code
// and the Python binding's exception type. Both front-ends classify through ClassifyError, so they cannot disagree.
//
//   kind       classes (and the floor that throws them)                          CLI       Python
//   kInput     ppo::ConfigError, engine::EnvConfigError, std::invalid_argument    exit 2    ValueError
//   kFile      ppo::ConfigFileError, nn::CheckpointError, engine::TraceError,     exit 2    gridppo.FileError
//              nn::FileReadError
//   kWrite     nn::FileWriteError, ppo::CheckpointWriteError                      exit 2    gridppo.WriteError
//   kNonFinite ppo::NonFiniteError                                                exit 2    gridppo.NonFiniteError
//   kRuntime   any other std::runtime_error (a PNG or GIF that cannot be written)  exit 2    gridppo.Error
//   kMemory    std::bad_alloc: an allocation failed (a memory limit, a huge input)  exit 2    MemoryError
//   kInternal  std::logic_error and anything else: a bug, not the user's doing     exit 70   RuntimeError
//
// engine/ and nn/ share no header (neither may include the other), so the family's root is the standard library's
// pair their classes already derive from: std::invalid_argument for a bad value, std::runtime_error for what the
// outside world did. ppo/ sees both floors, so the one classification lives here.
#pragma once

#include <exception>

namespace gridppo::ppo {

enum class ErrorKind { kInput, kFile, kWrite, kNonFinite, kRuntime, kMemory, kInternal };

ErrorKind ClassifyError(const std::exception& e);
// The CLI's exit status for an error of this kind (2 for the user's errors, 70 for internal ones, as EX_SOFTWARE).
int ExitCodeFor(ErrorKind kind);
// "error" for the user's errors, "internal error" for bugs: the CLI's message prefix.
const char* ErrorLabel(ErrorKind kind);

}  // namespace gridppo::ppo
