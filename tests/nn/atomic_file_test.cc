// WriteFileAtomically and AtomicFileWriter: the pieces land whole, replace the old file, leave no temp file; a failed
// or abandoned write names the path and leaves the target untouched.
#include "nn/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_util.h"

namespace gridppo::nn {
namespace {
namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(AtomicFileTest, WritesThePiecesInOrderAndReplacesTheOldFile) {
  const fs::path dir = testing::TempDir();
  const fs::path f = dir / "config.toml";
  WriteFileAtomically(f.string(), "old");
  const std::string a = "first,", b = std::string("\0second", 7);
  WriteFileAtomically(f.string(), {std::span<const char>(a), std::span<const char>(b)});
  EXPECT_EQ(Slurp(f), a + b);
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1u);  // no temp file left beside it
  fs::remove_all(dir);
}

TEST(AtomicFileTest, AFailedWriteNamesThePathAndKeepsTheTarget) {
  const fs::path dir = testing::TempDir();
  const fs::path missing = dir / "no-such-dir" / "eval.json";
  try {
    WriteFileAtomically(missing.string(), "x");
    FAIL() << "wrote into a missing directory";
  } catch (const FileWriteError& e) {
    EXPECT_EQ(std::string(e.what()), missing.string() + ": cannot create a temporary file: No such file or directory");
  }
  fs::remove_all(dir);
}

TEST(AtomicFileTest, AnAbandonedStreamLeavesTheOldFileAndNoTempFile) {
  const fs::path dir = testing::TempDir();
  const fs::path f = dir / "episode.gif";
  WriteFileAtomically(f.string(), "old");
  {
    AtomicFileWriter out(f.string());
    out.Write(std::string_view("half of a new"));
    size_t entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
    EXPECT_EQ(entries, 2u);  // the temp file grows beside the target
    EXPECT_EQ(Slurp(f), "old");
  }  // destroyed without Commit(): an error or an interrupt on the way
  EXPECT_EQ(Slurp(f), "old");
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1u);
  AtomicFileWriter out(f.string());
  out.Write(std::string_view("new, "));
  out.Write(std::string_view("whole"));
  out.Commit();
  EXPECT_EQ(Slurp(f), "new, whole");
  fs::remove_all(dir);
}

TEST(AtomicFileTest, TheFileGetsTheUmasksPermissionsNotMkstemps) {
  const fs::path dir = testing::TempDir();
  const mode_t old = ::umask(022);
  WriteFileAtomically((dir / "a.png").string(), "x");
  ::umask(old);
  struct stat st {};
  ASSERT_EQ(::stat((dir / "a.png").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  fs::remove_all(dir);
}

TEST(AtomicFileTest, RecognizesItsOwnTempFileNames) {
  EXPECT_TRUE(IsAtomicTempFile(".latest.safetensors.tmp-a1B2c3"));
  EXPECT_TRUE(IsAtomicTempFile(".config.toml.tmp-XXXXXX"));
  EXPECT_FALSE(IsAtomicTempFile("latest.safetensors"));
  EXPECT_FALSE(IsAtomicTempFile("config.toml.tmp"));  // the old fixed name is not ours any more
  EXPECT_FALSE(IsAtomicTempFile("."));
}

}  // namespace
}  // namespace gridppo::nn
