// A scratch path per test: GoogleTest's temp dir + the test suite, the process id (ctest runs test programs in
// parallel, one process per test) and the caller's name. Every test program shares this one.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <string>

namespace gridppo::test {

inline std::string TempPath(const std::string& name) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string suite = info != nullptr ? info->test_suite_name() : "setup";
  return ::testing::TempDir() + "gridppo_" + suite + "_" + std::to_string(::getpid()) + "_" + name;
}

}  // namespace gridppo::test
