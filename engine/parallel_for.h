// The one seam between gridppo's parallel loops and the threads that run them: ParallelFor(n, f) calls f(0..n-1),
// each index once, on the workers of the current WorkerArena, and returns when all are done.
//
// Two back ends with one contract:
//   - oneTBB (every normal build): one task per index (simple partitioner, grain 1), because each index is a whole
//     env block or policy chunk, already sized for a worker;
//   - std::thread (GRIDPPO_STD_THREAD_PARALLEL, set by ThreadSanitizer builds): each call starts its workers and
//     joins them. Debian's libtbb is not built with TSan, so TSan cannot see the synchronization inside TBB's task
//     handoff and reports every parallel_for as a race. With threads it sees create and join, so the same loop
//     bodies, on the same data, are checked for real races instead of being left out of the TSan stage.
// Callers never depend on which worker runs which index: results are the same for any worker count.
//
// Threading: ParallelFor may be called from any thread, also nested inside another ParallelFor (TBB runs the inner
// loop on the same arena; the std::thread back end runs it on fresh threads). A WorkerArena is built and destroyed
// by one thread; Execute runs on the calling thread and limits the loops it starts to the arena's slots.
#pragma once

#include <algorithm>
#include <utility>

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

namespace gridppo::engine {

// The parallelism the process allows now (tbb::global_control, set from --threads / run.threads), at least 1.
int AllowedParallelism();

// CurrentParallelism() (per back end below): the workers a ParallelFor started on the calling thread may use now,
// that is the allowed parallelism limited by the WorkerArena the thread executes in.

// Both back ends are always compiled (so the tests check the std::thread one in every build); the macro picks the
// one the project uses.
namespace std_thread_backend {

namespace parallel_detail {
// Slots of the arena the calling thread executes in (0 = none: AllowedParallelism()).
inline thread_local int arena_slots = 0;
}  // namespace parallel_detail

class WorkerArena {
 public:
  explicit WorkerArena(int slots) : slots_(std::max(1, slots)) {}
  template <typename F>
  void Execute(F&& f) {
    struct Restore {
      int outer = parallel_detail::arena_slots;
      ~Restore() { parallel_detail::arena_slots = outer; }
    } restore;
    parallel_detail::arena_slots = slots_;
    f();
  }
  int slots() const { return slots_; }

 private:
  int slots_;
};

inline int CurrentParallelism() {
  return parallel_detail::arena_slots > 0 ? parallel_detail::arena_slots : AllowedParallelism();
}

template <typename F>
void ParallelFor(int n, F&& f) {
  if (n <= 0) return;
  const int slots = CurrentParallelism();
  const int workers = std::min(n, slots);
  if (workers <= 1) {
    for (int i = 0; i < n; ++i) f(i);
    return;
  }
  // As TBB does: the first exception stops the handing out of indices and is rethrown on the calling thread.
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto drain = [&] {
    for (int i = next.fetch_add(1, std::memory_order_relaxed); i < n; i = next.fetch_add(1, std::memory_order_relaxed)) {
      try {
        f(i);
      } catch (...) {
        const std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(n, std::memory_order_relaxed);
      }
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(static_cast<size_t>(workers - 1));
  for (int w = 1; w < workers; ++w) {
    threads.emplace_back([&, slots] {
      parallel_detail::arena_slots = slots;
      drain();
    });
  }
  drain();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace std_thread_backend

namespace tbb_backend {

class WorkerArena {
 public:
  explicit WorkerArena(int slots) : arena_(std::max(1, slots)) {}
  template <typename F>
  void Execute(F&& f) {
    arena_.execute(std::forward<F>(f));
  }
  int slots() const { return arena_.max_concurrency(); }

 private:
  tbb::task_arena arena_;
};

inline int CurrentParallelism() {
  return std::max(1, std::min(AllowedParallelism(), tbb::this_task_arena::max_concurrency()));
}

template <typename F>
void ParallelFor(int n, F&& f) {
  if (n <= 0) return;
  if (n == 1) {  // skip the scheduler
    f(0);
    return;
  }
  tbb::parallel_for(
      tbb::blocked_range<int>(0, n, 1),
      [&](const tbb::blocked_range<int>& r) {
        for (int i = r.begin(); i < r.end(); ++i) f(i);
      },
      tbb::simple_partitioner());
}

}  // namespace tbb_backend

#if defined(GRIDPPO_STD_THREAD_PARALLEL)
using std_thread_backend::CurrentParallelism;
using std_thread_backend::ParallelFor;
using std_thread_backend::WorkerArena;
#else
using tbb_backend::CurrentParallelism;
using tbb_backend::ParallelFor;
using tbb_backend::WorkerArena;
#endif

}  // namespace gridppo::engine
