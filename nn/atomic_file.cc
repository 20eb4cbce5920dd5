// mkstemp + write + fsync + rename + directory fsync, with the temp file removed on every failure path.
#include "nn/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

namespace gridppo::nn {
namespace {

constexpr std::string_view kTempInfix = ".tmp-";

[[noreturn]] void Fail(const std::string& path, const char* what, int err) {
  throw FileWriteError(path + ": " + what + ": " + std::strerror(err));
}

}  // namespace

void WriteFileAtomically(const std::string& path, std::initializer_list<std::span<const char>> pieces) {
  const std::filesystem::path target(path);
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  // Appended piece by piece: GCC 12 misreports `"." + s` as an overlapping memcpy (its bug 105329).
  std::string name(".");
  name.append(target.filename().string()).append(kTempInfix).append("XXXXXX");
  const std::string pattern = (dir / name).string();
  std::vector<char> tmpl(pattern.begin(), pattern.end());
  tmpl.push_back('\0');
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) Fail(path, "cannot create a temporary file", errno);
  const std::string tmp = tmpl.data();
  auto fail = [&](const char* what, int err, bool close_fd) {
    if (close_fd) ::close(fd);
    ::unlink(tmp.c_str());
    Fail(path, what, err);
  };
  for (std::span<const char> piece : pieces) {
    for (size_t done = 0; done < piece.size();) {
      const ssize_t w = ::write(fd, piece.data() + done, piece.size() - done);
      if (w < 0 && errno == EINTR) continue;
      if (w < 0) fail("write failed", errno, true);
      done += static_cast<size_t>(w);
    }
  }
  if (::fsync(fd) != 0) fail("fsync failed", errno, true);
  if (::close(fd) != 0) fail("close failed", errno, false);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename the temporary file into place", errno, false);
  // The rename is durable only once the directory entry is on disk.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void WriteFileAtomically(const std::string& path, std::string_view text) {
  WriteFileAtomically(path, {std::span<const char>(text.data(), text.size())});
}

bool IsAtomicTempFile(std::string_view name) {
  return name.size() > 1 && name[0] == '.' && name.find(kTempInfix) != std::string_view::npos;
}

}  // namespace gridppo::nn
