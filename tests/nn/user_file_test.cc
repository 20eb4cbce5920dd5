// ReadUserFile: regular files within the limit are read whole; directories, devices and FIFOs (also behind a
// symlink) and oversized files are refused with a message naming the path, without reading or blocking.
#include "nn/user_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_util.h"

namespace gridppo::nn {
namespace {

namespace fs = std::filesystem;

std::string ReadErrorOf(const std::string& path, std::size_t limit = 1 << 20) {
  try {
    (void)ReadUserFile(path, limit, "config file");
  } catch (const FileReadError& e) {
    return e.what();
  }
  return "(read)";
}

class UserFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::TempDir(); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(UserFileTest, RegularFilesAreReadWhole) {
  const std::string path = (dir_ / "a.toml").string();
  std::ofstream(path) << "x = 1\n";
  EXPECT_EQ(ReadUserFile(path, 6, "config file"), "x = 1\n");
  std::ofstream(path, std::ios::trunc).flush();
  EXPECT_EQ(ReadUserFile(path, 6, "config file"), "");
}

TEST_F(UserFileTest, OversizedFilesAreRefused) {
  const std::string path = (dir_ / "big.toml").string();
  std::ofstream(path) << std::string(3 << 20, 'x');
  EXPECT_EQ(ReadErrorOf(path, std::size_t{1} << 20),
            "cannot read config file '" + path + "' (3145728 bytes exceed the 1 MiB limit for a config file)");
}

TEST_F(UserFileTest, NonRegularFilesAreRefusedAlsoThroughASymlink) {
  EXPECT_EQ(ReadErrorOf(dir_.string()), "cannot read config file '" + dir_.string() +
                                        "' (it is a directory, not a regular file)");
  EXPECT_EQ(ReadErrorOf("/dev/zero"), "cannot read config file '/dev/zero' (it is a character device, not a regular file)");
  const fs::path link = dir_ / "zero.toml";
  fs::create_symlink("/dev/zero", link);
  EXPECT_EQ(ReadErrorOf(link.string()),
            "cannot read config file '" + link.string() + "' (it is a character device, not a regular file)");
  // A FIFO with no writer: open() would block forever without O_NONBLOCK.
  const fs::path fifo = dir_ / "fifo.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(ReadErrorOf(fifo.string()), "cannot read config file '" + fifo.string() + "' (it is a FIFO, not a regular file)");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_EQ(ReadErrorOf((dir_ / "missing").string()),
            "cannot read config file '" + (dir_ / "missing").string() + "' (No such file or directory)");
}

}  // namespace
}  // namespace gridppo::nn
