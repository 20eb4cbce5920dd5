// Reliability under a memory limit (RLIMIT_AS, as `prlimit --as` or `ulimit -v` sets it): an allocation that fails
// anywhere is exit 2 with "out of memory" and what was being read, never an abort (SIGABRT) or "internal error";
// and the learner's memory budget counts the limit, not only the machine's MemAvailable.
#include <cstdint>
#include <optional>
#include <string>

#include "ppo/memory_budget.h"
#include "reliability_support.h"

namespace gridppo::reliability_test {
namespace {

// ASan reserves terabytes of address space for its shadow memory: under any RLIMIT_AS it cannot start.
#if defined(__SANITIZE_ADDRESS__)
#define GRIDPPO_SKIP_UNDER_ASAN() GTEST_SKIP() << "RLIMIT_AS and AddressSanitizer exclude each other"
#else
#define GRIDPPO_SKIP_UNDER_ASAN() (void)0
#endif

// A limit of 400 MiB of address space: a `gridppo` process starts in under 100 MiB and replays the golden traces in
// that, and a trace line of 16M actions needs more (its text three times over and 16 bytes per parsed number).
constexpr rlim_t kLimitBytes = rlim_t{400} << 20;

TEST(ReliabilityMemoryTest, ATraceTooLargeForTheLimitIsExit2NamingTheFileNotAnAbort) {
  GRIDPPO_SKIP_UNDER_ASAN();
  TempDir tmp;
  // One line of 16M actions (32 MB of text). Freeing the half-built tree, the JSON library's destructor allocated,
  // threw inside noexcept and aborted (exit 134).
  const fs::path trace = tmp / "big.jsonl";
  {
    std::string line = "{\"id\":\"big\",\"walls\":[],\"actions\":[";
    const size_t n = size_t{16} << 20;
    line.reserve(line.size() + 2 * n + 8);
    for (size_t k = 0; k < n; ++k) line += k ? ",2" : "2";
    line += "]}\n";
    WriteFile(trace, line);
  }
  SpawnOptions o;
  o.address_space_limit = kLimitBytes;
  std::string err;
  const int code = RunCli({"replay", trace.string()}, tmp / "replay", &err, o);
  EXPECT_EQ(code, 2) << err;
  EXPECT_EQ(err.rfind("gridppo: error: out of memory reading trace file '" + trace.string() + "' (std::bad_alloc)",
                      0),
            0u)
      << err;
  // The same limit replays a small trace: the failure above is the trace's size, not the limit itself.
  const std::string golden = std::string(GRIDPPO_SHARED_DIR) + "/golden/public.jsonl";
  EXPECT_EQ(RunCli({"replay", golden}, tmp / "small", &err, o), 0) << err;
}

TEST(ReliabilityMemoryTest, ARunLargerThanTheAddressSpaceLimitIsRefusedNamingTheLimit) {
  // About 1.5 GB of rollout buffers, beyond a 1 GB address-space limit; the budget read only MemAvailable, and the
  // learner then failed half-way with "internal error: std::bad_alloc".
  const std::optional<std::uint64_t> free_bytes = ppo::ReadMemoryLimits().mem_available;
  GRIDPPO_SKIP_UNDER_ASAN();
  if (!free_bytes || *free_bytes < (std::uint64_t{3} << 30)) GTEST_SKIP() << "needs 3 GiB of MemAvailable";
  TempDir tmp;
  SpawnOptions o;
  o.address_space_limit = rlim_t{1000000000};
  std::string err;
  const int code = RunCli({"train", "--preset", "phase1", "--set", "env.n_envs=1024", "--set", "ppo.n_steps=1024",
                           "--set", "ppo.batch_size=1024", "--quiet", "--out", (tmp / "run").string()},
                          tmp / "train", &err, o);
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find("available (RLIMIT_AS, the address-space limit of 1000000000 bytes less the "), std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(Latest(tmp / "run"))) << "a refused run trained";
}

}  // namespace
}  // namespace gridppo::reliability_test
