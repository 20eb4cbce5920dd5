// ParallelFor: indices -> workers -> done. Both back ends (oneTBB, and the std::thread one TSan builds use) must call
// every index exactly once, leave no write unseen by the caller, rethrow a body's exception on the calling thread,
// run nested loops, and keep to an arena's slots. Typed over the back end, so every build checks both.
#include "engine/parallel_for.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace gridppo::engine {
namespace {

struct TbbBackend {
  using Arena = tbb_backend::WorkerArena;
  template <typename F>
  static void For(int n, F&& f) {
    tbb_backend::ParallelFor(n, std::forward<F>(f));
  }
};
struct StdThreadBackend {
  using Arena = std_thread_backend::WorkerArena;
  template <typename F>
  static void For(int n, F&& f) {
    std_thread_backend::ParallelFor(n, std::forward<F>(f));
  }
};

template <typename B>
class ParallelForTest : public ::testing::Test {};
using Backends = ::testing::Types<TbbBackend, StdThreadBackend>;
TYPED_TEST_SUITE(ParallelForTest, Backends);

TYPED_TEST(ParallelForTest, CallsEveryIndexExactlyOnceAndTheCallerSeesEveryWrite) {
  for (int n : {0, 1, 2, 3, 17, 1000}) {
    std::vector<int> calls(static_cast<size_t>(n), 0);  // plain ints: the join must publish them
    TypeParam::For(n, [&](int i) { ++calls[static_cast<size_t>(i)]; });
    EXPECT_EQ(std::count(calls.begin(), calls.end(), 1), n) << "n=" << n;
  }
}

TYPED_TEST(ParallelForTest, RethrowsABodysExceptionOnTheCallingThread) {
  std::atomic<int> ran{0};
  EXPECT_THROW(TypeParam::For(64,
                              [&](int i) {
                                ran.fetch_add(1);
                                if (i == 5) throw std::runtime_error("block 5 failed");
                              }),
               std::runtime_error);
  EXPECT_GE(ran.load(), 1);
}

TYPED_TEST(ParallelForTest, RunsNestedLoops) {
  std::vector<int> sums(8, 0);
  TypeParam::For(8, [&](int i) {
    std::vector<int> part(16, 0);
    TypeParam::For(16, [&](int j) { part[static_cast<size_t>(j)] = i * j; });
    sums[static_cast<size_t>(i)] = std::accumulate(part.begin(), part.end(), 0);
  });
  for (int i = 0; i < 8; ++i) EXPECT_EQ(sums[static_cast<size_t>(i)], i * 120);
}

TYPED_TEST(ParallelForTest, AnArenaOfOneSlotRunsOneIndexAtATime) {
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 2);
  typename TypeParam::Arena arena(1);
  EXPECT_EQ(arena.slots(), 1);
  std::atomic<int> running{0}, most{0};
  std::thread driver([&] {
    arena.Execute([&] {
      TypeParam::For(32, [&](int) {
        const int now = running.fetch_add(1) + 1;
        int seen = most.load();
        while (now > seen && !most.compare_exchange_weak(seen, now)) {
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        running.fetch_sub(1);
      });
    });
  });
  driver.join();
  EXPECT_EQ(most.load(), 1);
}

TEST(AllowedParallelism, FollowsTheGlobalControlAndIsAtLeastOne) {
  {
    tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 1);
    EXPECT_EQ(AllowedParallelism(), 1);
  }
  EXPECT_GE(AllowedParallelism(), 1);
}

}  // namespace
}  // namespace gridppo::engine
