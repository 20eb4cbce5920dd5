// The user-error family: every typed error of every floor lands in its kind, so the CLI and the Python binding
// (which both classify through ClassifyError) map it the same way.
#include "ppo/errors.h"

#include <gtest/gtest.h>

#include <new>
#include <stdexcept>

#include "engine/env_config.h"
#include "engine/trace.h"
#include "nn/atomic_file.h"
#include "nn/safetensors.h"
#include "ppo/config.h"
#include "ppo/trainer.h"

namespace gridppo::ppo {
namespace {

TEST(ErrorsTest, EveryTypedErrorHasItsKind) {
  EXPECT_EQ(ClassifyError(ConfigError("ppo.lr must be > 0")), ErrorKind::kInput);
  EXPECT_EQ(ClassifyError(engine::EnvConfigError("env.size must be >= 5")), ErrorKind::kInput);
  EXPECT_EQ(ClassifyError(std::invalid_argument("eval episodes must be >= 1")), ErrorKind::kInput);
  EXPECT_EQ(ClassifyError(ConfigFileError("x.toml: cannot open")), ErrorKind::kFile);
  EXPECT_EQ(ClassifyError(nn::CheckpointError("a.safetensors: truncated")), ErrorKind::kFile);
  EXPECT_EQ(ClassifyError(engine::TraceError("line 3: bad json")), ErrorKind::kFile);
  EXPECT_EQ(ClassifyError(nn::FileWriteError("disk full")), ErrorKind::kWrite);
  EXPECT_EQ(ClassifyError(CheckpointWriteError("disk full")), ErrorKind::kWrite);
  EXPECT_EQ(ClassifyError(NonFiniteError("loss is NaN")), ErrorKind::kNonFinite);
  EXPECT_EQ(ClassifyError(std::runtime_error("png")), ErrorKind::kRuntime);
  EXPECT_EQ(ClassifyError(std::logic_error("RunUpdate after the last update")), ErrorKind::kInternal);
  // Running out of memory is the input's or the limit's doing (exit 2, Python's MemoryError), not a bug.
  EXPECT_EQ(ClassifyError(std::bad_alloc()), ErrorKind::kMemory);
  EXPECT_EQ(ClassifyError(std::bad_array_new_length()), ErrorKind::kMemory);
}

TEST(ErrorsTest, OnlyBugsLeaveTheUsersExitCode) {
  for (ErrorKind k : {ErrorKind::kInput, ErrorKind::kFile, ErrorKind::kWrite, ErrorKind::kNonFinite,
                      ErrorKind::kRuntime, ErrorKind::kMemory}) {
    EXPECT_EQ(ExitCodeFor(k), 2);
    EXPECT_STREQ(ErrorLabel(k), "error");
  }
  EXPECT_EQ(ExitCodeFor(ErrorKind::kInternal), 70);
  EXPECT_STREQ(ErrorLabel(ErrorKind::kInternal), "internal error");
}

}  // namespace
}  // namespace gridppo::ppo
