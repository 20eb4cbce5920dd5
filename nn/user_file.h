// Reading a file the user named: path -> open (non-blocking, so a FIFO cannot hang the open) -> fstat of what was
// opened (so a symlink is judged by its target) -> refused unless a regular file no larger than the caller's limit
// -> its bytes. Directories, /dev/zero, FIFOs and sockets get a message instead of an endless read or a hang, and no
// file is read past its limit (a file that grows while it is read is cut at the limit and refused).
//
// Every loader of a user file goes through here: checkpoints, --config TOML files, replay traces, and every file a
// run reads back from its directory (progress.csv, rollbacks.log, best_score.txt, best_pending.txt, eval.json, the
// lock's pid), which a user can replace as easily as any other. It sits in nn/
// beside the atomic writer, the lowest floor that safetensors and ppo/ can see; engine/ parses trace text and leaves
// the reading to its callers.
// Threading: stateless; any thread.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>

namespace gridppo::nn {

// The limits, stated in the README's Reliability section.
inline constexpr std::size_t kMaxCheckpointBytes = std::size_t{4} << 30;  // 4 GiB
inline constexpr std::size_t kMaxConfigBytes = std::size_t{1} << 20;      // 1 MiB
inline constexpr std::size_t kMaxTraceBytes = std::size_t{256} << 20;     // 256 MiB
inline constexpr std::size_t kMaxRunLogBytes = std::size_t{1} << 30;      // 1 GiB: progress.csv, rollbacks.log
inline constexpr std::size_t kMaxRunNoteBytes = std::size_t{1} << 20;     // 1 MiB: best_score.txt, eval.json, ...

// A user file that cannot be read whole: "cannot read <what> '<path>' (<why>)".
class FileReadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The whole file. `what` names it in messages ("checkpoint", "config file", "trace file"). Throws FileReadError:
// missing or unreadable, not a regular file (naming what it is), or larger than max_bytes.
std::string ReadUserFile(const std::string& path, std::size_t max_bytes, const std::string& what);

// The same for a file a run may not have yet (progress.csv before the first update, best_pending.txt): nullopt when
// nothing at all is at `path`. Anything that is there (a dangling symlink, a FIFO) is judged as ReadUserFile judges it.
std::optional<std::string> ReadUserFileIfPresent(const std::string& path, std::size_t max_bytes,
                                                 const std::string& what);

// The same for a text file that may be gzipped (the suite's golden traces are .jsonl.gz): a file that starts with
// gzip's magic bytes is inflated, and refused when it inflates past max_bytes or is not valid gzip.
std::string ReadUserText(const std::string& path, std::size_t max_bytes, const std::string& what);

}  // namespace gridppo::nn
