// The session pool's share of the cores: sessions running at once never ask for more threads than the process
// allows, and a session gets more than one only when cores would otherwise be idle.
#include "tools/session_pool.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

namespace gridppo::tools {
namespace {

TEST(SessionPoolTest, SessionsSplitTheAllowedThreads) {
  const tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
  EXPECT_EQ(SessionThreads(2), 1);  // reproduce/ablate's --jobs 2 on 2 cores: one thread per run
  EXPECT_EQ(SessionThreads(3), 1);
  EXPECT_EQ(SessionThreads(1), 2);  // --jobs 1 (or a single run): both cores
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  EXPECT_EQ(SessionThreads(1), 1);
}

}  // namespace
}  // namespace gridppo::tools
