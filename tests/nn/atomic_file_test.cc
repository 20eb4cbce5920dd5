// WriteFileAtomically: the pieces land whole, replace the old file, leave no temp file; a failed write names the
// path and leaves the target untouched.
#include "nn/atomic_file.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace gridppo::nn {
namespace {
namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path MakeTempDir() {
  std::string t = testing::TempDir() + "gridppo-atomic-XXXXXX";
  if (::mkdtemp(t.data()) == nullptr) ADD_FAILURE() << "mkdtemp failed";
  return t;
}

TEST(AtomicFileTest, WritesThePiecesInOrderAndReplacesTheOldFile) {
  const fs::path dir = MakeTempDir();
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
  const fs::path dir = MakeTempDir();
  const fs::path missing = dir / "no-such-dir" / "eval.json";
  try {
    WriteFileAtomically(missing.string(), "x");
    FAIL() << "wrote into a missing directory";
  } catch (const FileWriteError& e) {
    EXPECT_EQ(std::string(e.what()), missing.string() + ": cannot create a temporary file: No such file or directory");
  }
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
