// open(O_NONBLOCK) + fstat + bounded read loop; see user_file.h.
#include "nn/user_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace gridppo::nn {
namespace {

const char* KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string MiB(std::size_t bytes) {
  return bytes % (std::size_t{1} << 30) == 0 ? std::to_string(bytes >> 30) + " GiB"
                                             : std::to_string(bytes >> 20) + " MiB";
}

}  // namespace

std::string ReadUserFile(const std::string& path, std::size_t max_bytes, const std::string& what) {
  const auto fail = [&](const std::string& why) -> FileReadError {
    return FileReadError("cannot read " + what + " '" + path + "' (" + why + ")");
  };
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw fail(std::strerror(errno));
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw fail(std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw fail(std::string("it is ") + KindOf(st.st_mode) + ", not a regular file");
  const auto limit_text = [&] { return "the " + MiB(max_bytes) + " limit for a " + what; };
  if (static_cast<std::size_t>(st.st_size) > max_bytes) {
    throw fail(std::to_string(st.st_size) + " bytes exceed " + limit_text());
  }
  // A regular file never blocks; the flag only kept open() from waiting on a FIFO.
  std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t done = 0;
  for (;;) {
    if (done == bytes.size()) {
      if (bytes.size() > max_bytes) throw fail("it grew past " + limit_text() + " while being read");
      bytes.resize(std::min(max_bytes + 1, bytes.size() + 65536));  // it may have grown since fstat
      if (done == bytes.size()) break;
    }
    const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw fail(std::string("read error: ") + std::strerror(errno));
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  bytes.resize(done);
  return bytes;
}

}  // namespace gridppo::nn
