// Durable whole-file replacement: byte pieces -> a unique temp file beside the target (mkstemp) -> fsync -> rename
// over the target -> fsync of the directory. A crash or a full disk leaves the old file or the new one, never half of
// one, and a stale temp file never has the target's name (RemoveStaleTempFiles finds them by their pattern).
//
// Every file gridppo writes whole goes through here: checkpoints, config.toml, eval.json, summary.md, progress.csv
// after a resume's cut, and the CLI's outputs (render's PNG and GIF, plots, reproduce's and ablate's CSV, JSON and
// markdown). The layering puts it in nn/, the lowest floor that both nn/safetensors and ppo/ can see.
//
// Threading: stateless; distinct paths may be written from any threads at once. One AtomicFileWriter per thread.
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

// The same for output made piece by piece (a GIF frame by frame), so it need not fit in memory: the temp file grows
// beside the target and replaces it at Commit(). Destroyed without Commit() (an error, an interrupt), it removes the
// temp file and the target is untouched. The file gets the usual permissions (0666 minus the umask).
//
//   AtomicFileWriter out("episode.gif");
//   out.Write(bytes);   // as often as needed
//   out.Commit();       // throws FileWriteError; the old file stays if it does
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::string& path);  // creates the temp file; throws FileWriteError
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void Write(std::span<const char> bytes);
  void Write(std::string_view text) { Write(std::span<const char>(text.data(), text.size())); }
  void Commit();
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void Fail(const char* what, int err);

  std::string path_, tmp_, dir_;
  int fd_ = -1;
};

// True for the temp-file names WriteFileAtomically uses for target `name` (".<name>.tmp-XXXXXX").
bool IsAtomicTempFile(std::string_view file_name);

}  // namespace gridppo::nn
