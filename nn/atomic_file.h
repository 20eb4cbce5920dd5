// Durable whole-file replacement: byte pieces -> a unique temp file beside the target (mkstemp) -> fsync -> rename
// over the target -> fsync of the directory. A crash or a full disk leaves the old file or the new one, never half of
// one, and a stale temp file never has the target's name (RemoveStaleTempFiles finds them by their pattern).
//
// Every file gridppo writes whole (checkpoints, config.toml, eval.json, summary.md, progress.csv after a resume's cut)
// goes through here; the layering puts it in nn/, the lowest floor that both nn/safetensors and ppo/ can see.
//
// Threading: stateless; distinct paths may be written from any threads at once.
#pragma once

#include <initializer_list>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace gridppo::nn {

// A write that failed; the message is "<path>: <what failed>: <strerror>", and the target is untouched.
class FileWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes the concatenation of pieces to path atomically. Throws FileWriteError.
void WriteFileAtomically(const std::string& path, std::initializer_list<std::span<const char>> pieces);
void WriteFileAtomically(const std::string& path, std::string_view text);

// True for the temp-file names WriteFileAtomically uses for target `name` (".<name>.tmp-XXXXXX").
bool IsAtomicTempFile(std::string_view file_name);

}  // namespace gridppo::nn
