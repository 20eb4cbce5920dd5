// mkstemp + write + fsync + rename + directory fsync, with the temp file removed on every failure path.
#include "nn/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace gridppo::nn {
namespace {

constexpr std::string_view kTempInfix = ".tmp-";

[[noreturn]] void Fail(const std::string& path, const char* what, int err) {
  throw FileWriteError(path + ": " + what + ": " + std::strerror(err));
}

// The process umask, read from /proc (umask(2) can only be read by setting it, which races with other threads).
mode_t Umask() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Umask:", 0) == 0) return static_cast<mode_t>(std::strtoul(line.c_str() + 6, nullptr, 8));
  }
  return 022;
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(const std::string& path) : path_(path) {
  const std::filesystem::path target(path);
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  dir_ = dir.string();
  // Appended piece by piece: GCC 12 misreports `"." + s` as an overlapping memcpy (its bug 105329).
  std::string name(".");
  name.append(target.filename().string()).append(kTempInfix).append("XXXXXX");
  const std::string pattern = (dir / name).string();
  std::vector<char> tmpl(pattern.begin(), pattern.end());
  tmpl.push_back('\0');
  fd_ = ::mkstemp(tmpl.data());
  if (fd_ < 0) nn::Fail(path_, "cannot create a temporary file", errno);
  tmp_ = tmpl.data();
  // mkstemp makes the file 0600; an output file gets what open(2) would have given it.
  if (::fchmod(fd_, 0666 & ~Umask()) != 0) Fail("cannot set the temporary file's mode", errno);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
}

void AtomicFileWriter::Fail(const char* what, int err) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_.c_str());
  tmp_.clear();
  nn::Fail(path_, what, err);
}

void AtomicFileWriter::Write(std::span<const char> bytes) {
  if (fd_ < 0) nn::Fail(path_, "write after the file was committed or failed", EBADF);
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t w = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) Fail("write failed", errno);
    done += static_cast<size_t>(w);
  }
}

void AtomicFileWriter::Commit() {
  if (fd_ < 0) nn::Fail(path_, "commit after the file was committed or failed", EBADF);
  if (::fsync(fd_) != 0) Fail("fsync failed", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) Fail("close failed", errno);
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) Fail("cannot rename the temporary file into place", errno);
  tmp_.clear();
  // The rename is durable only once the directory entry is on disk.
  const int dfd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void WriteFileAtomically(const std::string& path, std::initializer_list<std::span<const char>> pieces) {
  AtomicFileWriter out(path);
  for (std::span<const char> piece : pieces) out.Write(piece);
  out.Commit();
}

void WriteFileAtomically(const std::string& path, std::string_view text) {
  WriteFileAtomically(path, {std::span<const char>(text.data(), text.size())});
}

bool IsAtomicTempFile(std::string_view name) {
  return name.size() > 1 && name[0] == '.' && name.find(kTempInfix) != std::string_view::npos;
}

}  // namespace gridppo::nn
