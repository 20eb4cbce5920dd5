// WorkerTeam: loops -> a fixed team -> done. Each loop runs every index once with every write seen by the caller,
// however the loops follow each other (back to back, with n changing, after the helpers fell asleep); a body's
// exception reaches the caller and leaves the team usable; the helpers really take indices; RunOnTeam keeps to the
// calling thread's arena; with one index per thread, other indices may wait for index 0. TSan runs this file too
// (concurrency_tests).
#include "engine/worker_team.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <future>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "engine/parallel_for.h"

namespace gridppo::engine {
namespace {

TEST(WorkerTeamTest, EveryLoopRunsEachIndexOnceAndTheCallerSeesEveryWrite) {
  for (int threads : {1, 2, 3, 4}) {
    WorkerTeam team(threads);
    EXPECT_EQ(team.threads(), threads);
    for (int n : {0, 1, 2, 3, 17, 1000}) {
      std::vector<int> calls(static_cast<size_t>(n), 0);  // plain ints: the join must publish them
      team.Run(n, [&](int i) { ++calls[static_cast<size_t>(i)]; });
      EXPECT_EQ(std::count(calls.begin(), calls.end(), 1), n) << "threads=" << threads << " n=" << n;
    }
  }
}

// Back to back, with n changing every loop: a helper that is still leaving loop k must not run an index of loop
// k + 1 with loop k's body, nor an index twice. Each loop stamps its number; a stale body would stamp an old one.
TEST(WorkerTeamTest, BackToBackLoopsOfChangingSizeNeverMixTheirIndices) {
  for (const auto spin : {WorkerTeam::kDefaultSpin, std::chrono::microseconds(0)}) {
    WorkerTeam team(3, spin);
    constexpr int kMaxN = 40;
    std::vector<int> stamp(kMaxN, -1), count(kMaxN, 0);
    for (int loop = 0; loop < 3000; ++loop) {
      const int n = 1 + (loop * 7) % kMaxN;
      std::fill(count.begin(), count.end(), 0);
      team.Run(n, [&, loop](int i) {
        stamp[static_cast<size_t>(i)] = loop;
        ++count[static_cast<size_t>(i)];
      });
      for (int i = 0; i < n; ++i) {
        ASSERT_EQ(stamp[static_cast<size_t>(i)], loop) << "loop " << loop << " index " << i;
        ASSERT_EQ(count[static_cast<size_t>(i)], 1) << "loop " << loop << " index " << i;
      }
      for (int i = n; i < kMaxN; ++i) ASSERT_EQ(count[static_cast<size_t>(i)], 0) << "loop " << loop;
    }
  }
}

// With no spin the helpers sleep on the futex after every loop, and the owner sleeps while it waits for them: the
// loops must still complete and be complete, also after pauses far longer than any spin.
TEST(WorkerTeamTest, LoopsCompleteWhenTheHelpersSleepBetweenThem) {
  WorkerTeam team(2, std::chrono::microseconds(0));
  for (int loop = 0; loop < 20; ++loop) {
    std::vector<int> calls(64, 0);
    team.Run(64, [&](int i) {
      if (i % 16 == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
      ++calls[static_cast<size_t>(i)];
    });
    ASSERT_EQ(std::count(calls.begin(), calls.end(), 1), 64) << "loop " << loop;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// A helper that wakes for a loop the owner has already run alone, while the owner destroys the team, must still see
// the shutdown. It once checked for shutdown before reading the generation, took the destructor's bump for a new
// loop and slept through it, so the destructor's join never returned (a CI run hung there). The seam holds the
// helper in that window until the destructor has bumped; a watchdog turns a hang into a failure.
std::atomic<bool> g_helper_held{false};
void HoldUntilTheDestructorBumps(const std::atomic<uint32_t>& generation) {
  g_helper_held.store(true);
  // A new team's generation is 0, the one loop below makes it 1, and the destructor's bump makes it 2 (after its
  // store to stop_).
  while (generation.load(std::memory_order_acquire) < 2) std::this_thread::yield();
}

TEST(WorkerTeamTest, DestroyingTheTeamAsAHelperWakesLateReturns) {
  std::promise<void> done;
  std::future<void> finished = done.get_future();
  WorkerTeam::test_after_wake.store(&HoldUntilTheDestructorBumps);
  std::thread owner([&] {
    for (int round = 0; round < 3; ++round) {
      g_helper_held.store(false);
      auto team = std::make_unique<WorkerTeam>(2, std::chrono::microseconds(0));
      std::atomic<int> ran{0};
      // The helper wakes for this loop and is held in the seam, so the owner runs both indices.
      team->Run(2, [&](int) { ran.fetch_add(1, std::memory_order_relaxed); });
      EXPECT_EQ(ran.load(), 2);
      while (!g_helper_held.load()) std::this_thread::yield();
      team.reset();
    }
    done.set_value();
  });
  if (finished.wait_for(std::chrono::seconds(60)) != std::future_status::ready) {
    ADD_FAILURE() << "a team's destructor did not return within 60 s: its helper slept through the shutdown";
    std::_Exit(1);  // the stuck join cannot be undone; end the program so that the suite goes on
  }
  owner.join();
  WorkerTeam::test_after_wake.store(nullptr);
}

TEST(WorkerTeamTest, RethrowsABodysExceptionOnTheCallerAndStaysUsable) {
  WorkerTeam team(2);
  std::atomic<int> ran{0};
  EXPECT_THROW(team.Run(64,
                        [&](int i) {
                          ran.fetch_add(1);
                          if (i == 5 || i == 40) throw std::runtime_error("block failed");
                        }),
               std::runtime_error);
  EXPECT_GE(ran.load(), 1);
  EXPECT_LE(ran.load(), 64);
  std::vector<int> calls(100, 0);
  team.Run(100, [&](int i) { ++calls[static_cast<size_t>(i)]; });
  EXPECT_EQ(std::count(calls.begin(), calls.end(), 1), 100);
}

// The helpers take indices: with bodies that take a while, some run on a thread other than the caller's. A busy
// machine may keep a helper off its core for one loop, so the test allows many loops before it gives up.
TEST(WorkerTeamTest, HelpersRunSomeOfTheIndices) {
  WorkerTeam team(2);
  const std::thread::id caller = std::this_thread::get_id();
  bool helped = false;
  for (int loop = 0; loop < 200 && !helped; ++loop) {
    std::mutex m;
    std::set<std::thread::id> ids;
    team.Run(8, [&](int) {
      std::this_thread::sleep_for(std::chrono::microseconds(300));
      const std::lock_guard lock(m);
      ids.insert(std::this_thread::get_id());
    });
    helped = std::any_of(ids.begin(), ids.end(), [&](std::thread::id id) { return id != caller; });
  }
  EXPECT_TRUE(helped);
}

TEST(WorkerTeamTest, WithOneIndexPerThreadTheOthersMayWaitForIndexZero) {
  // Index 0 publishes progress step by step and the others wait for each step: were index 0 ever left untaken while
  // another index waits, the loop would hang (and ctest's timeout would fail it). Short and long spins, so that the
  // helpers are sometimes asleep when the loop starts and the owner sometimes takes every index.
  for (int threads : {1, 2, 3}) {
    for (const auto spin : {std::chrono::microseconds(0), WorkerTeam::kDefaultSpin}) {
      WorkerTeam team(threads, spin);
      for (int loop = 0; loop < 300; ++loop) {
        std::atomic<int> progress{0};
        std::vector<int> seen(static_cast<size_t>(threads), 0);
        constexpr int kSteps = 20;
        team.Run(threads, [&](int i) {
          if (i == 0) {
            for (int s = 1; s <= kSteps; ++s) progress.store(s, std::memory_order_release);
            return;
          }
          for (int s = 1; s <= kSteps; ++s) {
            while (progress.load(std::memory_order_acquire) < s) std::this_thread::yield();
          }
          seen[static_cast<size_t>(i)] = progress.load(std::memory_order_acquire);
        });
        for (int i = 1; i < threads; ++i) ASSERT_EQ(seen[static_cast<size_t>(i)], kSteps) << threads << " threads";
      }
    }
  }
}

TEST(WorkerTeamTest, RunOnTeamKeepsToTheCallersArena) {
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 2);
  std::unique_ptr<WorkerTeam> team;
  WorkerArena one(1);
  one.Execute([&] {
    std::vector<int> calls(16, 0);
    RunOnTeam(team, 16, [&](int i) { ++calls[static_cast<size_t>(i)]; });
    EXPECT_EQ(std::count(calls.begin(), calls.end(), 1), 16);
  });
  EXPECT_EQ(team, nullptr) << "a one-slot arena must start no threads";
  WorkerArena two(2);
  two.Execute([&] {
    std::vector<int> calls(16, 0);
    RunOnTeam(team, 16, [&](int i) { ++calls[static_cast<size_t>(i)]; });
    EXPECT_EQ(std::count(calls.begin(), calls.end(), 1), 16);
    RunOnTeam(team, 1, [&](int i) { ++calls[static_cast<size_t>(i)]; });  // one index: no team needed
    EXPECT_EQ(calls[0], 2);
  });
  ASSERT_NE(team, nullptr);
  EXPECT_EQ(team->threads(), 2);
}

}  // namespace
}  // namespace gridppo::engine
