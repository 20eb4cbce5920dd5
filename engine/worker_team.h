// WorkerTeam: indices 0..n-1 of back-to-back fork-join loops -> a fixed team of threads that stays awake between
// them -> done. It serves the loops that run once per vector step (BatchedEnv::Step, the sync rollout's blocks),
// where a vector step of 4096 envs is about 45 us of work per thread and a oneTBB fork and join costs about 13 us of
// it (README, "Where the env's second thread goes"). The team's helpers spin on a generation counter for a bounded
// time after each loop, so the next vector step's loop starts without a wake-up; then they sleep on it (a futex),
// so an idle team costs nothing and cannot starve another process of its core for longer than the spin budget.
//
// The contract is ParallelFor's: every index runs once, the caller sees every write when Run returns, the first
// exception stops the handing out of indices and is rethrown on the calling thread, and no result depends on which
// thread ran which index. Built on std::thread and std::atomic only, so ThreadSanitizer sees all its
// synchronization and the same team runs in every build.
//
// One ordering guarantee beyond ParallelFor's: in Run(n, f) with n == threads(), the owner takes index 0 before
// anything else and a helper takes its own index before any other, so index 0 is running before any other index
// can wait for it (on a team without helpers, indices run in order, index 0 to its end first). A body for index
// i > 0 may therefore wait for index 0's progress, never the reverse: the rollout's value lane relies on it.
//
// Threading: the team is built, driven (Run) and destroyed by one owner thread at a time; the owner runs indices
// too. Its helpers call the body only inside the owner's Run. A body must not call Run on the same team.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <thread>
#include <type_traits>
#include <utility>
#include <memory>
#include <vector>

#include "engine/parallel_for.h"

namespace gridppo::engine {

class WorkerTeam {
 public:
  // How long a helper keeps spinning for the next loop before it sleeps.
  static constexpr std::chrono::microseconds kDefaultSpin{200};

  // `threads` counts the owner: threads - 1 helpers are started (none for threads <= 1).
  explicit WorkerTeam(int threads, std::chrono::microseconds spin = kDefaultSpin);
  ~WorkerTeam();
  WorkerTeam(const WorkerTeam&) = delete;
  WorkerTeam& operator=(const WorkerTeam&) = delete;

  int threads() const { return static_cast<int>(helpers_.size()) + 1; }

  // Test seam: when set, every helper calls it with the team's generation counter after each wake-up, between
  // reading the generation it will act on and checking for shutdown, the window a shutdown must not fall through.
  // Set and clear it while no team exists.
  static inline std::atomic<void (*)(const std::atomic<uint32_t>& generation)> test_after_wake{nullptr};

  template <typename F>
  void Run(int n, F&& f) {
    using Body = std::remove_reference_t<F>;
    if (n <= 0) return;
    if (helpers_.empty() || n == 1) {
      for (int i = 0; i < n; ++i) f(i);
      return;
    }
    RunErased(
        n, [](void* body, int i) { (*static_cast<Body*>(body))(i); },
        const_cast<void*>(static_cast<const void*>(&f)));
  }

 private:
  using Call = void (*)(void*, int);

  void RunErased(int n, Call call, void* body);
  // Thread `self` takes indices of loop `gen`, its own share first, and runs them until none is left.
  void Drain(int self, uint32_t gen);
  // Counts `count` indices of a loop of n as finished, waking the owner if it sleeps on the last one.
  void Finish(int count, int n);
  void HelperLoop(int self);

  // The loop being run: written by the owner before it publishes the generation in the shares, read by a thread only
  // while it holds a ticket of that generation, and the owner's Run does not return while a ticket is unfinished.
  Call call_ = nullptr;
  void* body_ = nullptr;
  std::exception_ptr error_;  // written by the first thread whose body threw, read by the owner after the join
  std::atomic<bool> failed_{false};
  std::atomic<int> n_{0};  // atomic: a helper reads it before it knows whether its ticket is current (worker_team.cc)

  // Each thread's contiguous share of the loop, (generation << 32) | next index in one word per share, so a helper
  // that wakes late cannot take an index of a newer loop for an older one. Thread k first drains share k, then
  // takes what is left of the others': shares keep neighbouring blocks on one core (interleaved blocks made the two
  // cores fight over the cache lines at every block edge, and ran no faster than one), stealing keeps a late
  // thread from holding up the loop.
  struct alignas(64) Share {
    std::atomic<uint64_t> ticket{0};
  };
  static int ShareBegin(int k, int n, int threads) {
    return static_cast<int>(static_cast<int64_t>(k) * n / threads);
  }
  // Takes and runs indices of share k of loop `gen` until it is empty or the loop failed; false if it failed.
  bool DrainShare(int k, uint32_t gen, int n);

  // Indices finished (or skipped after an exception) in the current loop; the owner waits for n.
  alignas(64) std::atomic<int> finished_{0};
  alignas(64) std::atomic<uint32_t> generation_{0};  // what helpers wait on; bumped per loop and at shutdown
  std::atomic<int> sleepers_{0};                     // helpers blocked in generation_.wait, so Run skips the futex
  std::atomic<bool> owner_sleeping_{false};          // the owner blocked in finished_.wait
  std::atomic<bool> stop_{false};
  const std::chrono::microseconds spin_;
  std::vector<Share> shares_;  // one per thread, the owner's first
  std::vector<std::thread> helpers_;
};

// Runs f(0..n-1) on `team`, first (re)built for min(n, CurrentParallelism()) threads when that differs from its
// size, so a loop inside a one-slot WorkerArena (a sweep's run) starts no threads; serially when that is 1. For an
// owner that keeps its team across calls (BatchedEnv, the rollout); called on the owner's thread.
template <typename F>
void RunOnTeam(std::unique_ptr<WorkerTeam>& team, int n, F&& f) {
  const int threads = std::min(n, CurrentParallelism());
  if (threads <= 1) {
    for (int i = 0; i < n; ++i) f(i);
    return;
  }
  if (!team || team->threads() != threads) team = std::make_unique<WorkerTeam>(threads);
  team->Run(n, std::forward<F>(f));
}

}  // namespace gridppo::engine
