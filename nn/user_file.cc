// open(O_NONBLOCK) + fstat + bounded read loop; see user_file.h.
#include "nn/user_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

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

std::optional<std::string> ReadUserFileIfPresent(const std::string& path, std::size_t max_bytes,
                                                 const std::string& what) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 && errno == ENOENT) return std::nullopt;
  return ReadUserFile(path, max_bytes, what);
}

std::string ReadUserText(const std::string& path, std::size_t max_bytes, const std::string& what) {
  std::string bytes = ReadUserFile(path, max_bytes, what);
  if (bytes.size() < 2 || static_cast<unsigned char>(bytes[0]) != 0x1f || static_cast<unsigned char>(bytes[1]) != 0x8b) {
    return bytes;
  }
  const auto fail = [&](const std::string& why) {
    return FileReadError("cannot read " + what + " '" + path + "' (" + why + ")");
  };
  z_stream z{};
  if (inflateInit2(&z, 15 + 16) != Z_OK) throw fail("zlib cannot start inflating");
  std::string text;
  z.next_in = reinterpret_cast<Bytef*>(bytes.data());
  z.avail_in = static_cast<uInt>(bytes.size());
  char chunk[1 << 16];
  int rc = Z_OK;
  // Concatenated gzip members (as `cat a.gz b.gz` makes) inflate one after the other.
  while (rc != Z_STREAM_END || z.avail_in > 0) {
    if (rc == Z_STREAM_END) inflateReset(&z);
    z.next_out = reinterpret_cast<Bytef*>(chunk);
    z.avail_out = sizeof chunk;
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      inflateEnd(&z);
      throw fail(rc == Z_BUF_ERROR ? "the gzip data is cut short" : "not valid gzip data");
    }
    text.append(chunk, sizeof chunk - z.avail_out);
    if (text.size() > max_bytes) {
      inflateEnd(&z);
      throw fail("it inflates past " + std::to_string(max_bytes) + " bytes");
    }
    if (rc == Z_OK && z.avail_in == 0 && z.avail_out != 0) {
      inflateEnd(&z);
      throw fail("the gzip data is cut short");
    }
  }
  inflateEnd(&z);
  return text;
}

}  // namespace gridppo::nn
