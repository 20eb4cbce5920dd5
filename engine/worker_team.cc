// WorkerTeam: the tickets that hand out a loop's indices share by share, the bounded spin, and the sleep on a futex.
//
// Why a thread reads n_ once it has seen loop g's generation, before any exchange, and call_ only after one: n_ is
// then loop g's or a later loop's, and a later loop's n_ is written only after the owner closed every share of g,
// so an exchange from (g, i) that succeeds proves the n_ read was g's. With i below the share's end the index is
// unfinished, so the owner is still inside loop g's Run and call_ and body_ are loop g's too. A thread that holds a
// stale (g, i) therefore never takes an index while the next loop's n_ and call_ are being written.
#include "engine/worker_team.h"

#include <algorithm>
#include <utility>

namespace gridppo::engine {
namespace {

constexpr uint64_t kClosed = 0xffffffffu;  // next index of a finished loop: above any n

uint32_t GenerationOf(uint64_t ticket) { return static_cast<uint32_t>(ticket >> 32); }
uint32_t IndexOf(uint64_t ticket) { return static_cast<uint32_t>(ticket); }
uint64_t Ticket(uint32_t gen, uint64_t index) { return (static_cast<uint64_t>(gen) << 32) | index; }

void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

// Spins until done() or the budget is spent, reading the clock every 64 pauses; true if done() came first.
template <typename Done>
bool SpinFor(std::chrono::microseconds budget, Done&& done) {
  const auto deadline = std::chrono::steady_clock::now() + budget;
  for (;;) {
    for (int k = 0; k < 64; ++k) {
      if (done()) return true;
      CpuRelax();
    }
    if (std::chrono::steady_clock::now() >= deadline) return done();
  }
}

}  // namespace

WorkerTeam::WorkerTeam(int threads, std::chrono::microseconds spin)
    : spin_(spin), shares_(static_cast<size_t>(std::max(1, threads))) {
  const int helpers = threads > 1 ? threads - 1 : 0;
  helpers_.reserve(static_cast<size_t>(helpers));
  for (int h = 1; h <= helpers; ++h) helpers_.emplace_back([this, h] { HelperLoop(h); });
}

WorkerTeam::~WorkerTeam() {
  stop_.store(true, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_seq_cst);
  generation_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

void WorkerTeam::RunErased(int n, Call call, void* body) {
  call_ = call;
  body_ = body;
  error_ = nullptr;
  failed_.store(false, std::memory_order_relaxed);
  finished_.store(0, std::memory_order_relaxed);
  n_.store(n, std::memory_order_release);
  const uint32_t gen = generation_.load(std::memory_order_relaxed) + 1;
  const int threads = this->threads();
  for (int k = 0; k < threads; ++k) {
    shares_[k].ticket.store(Ticket(gen, static_cast<uint64_t>(ShareBegin(k, n, threads))), std::memory_order_release);
  }
  generation_.store(gen, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) > 0) generation_.notify_all();

  Drain(0, gen);

  const auto joined = [&] { return finished_.load(std::memory_order_acquire) == n; };
  if (!SpinFor(spin_, joined)) {
    owner_sleeping_.store(true, std::memory_order_seq_cst);
    for (int f = finished_.load(std::memory_order_seq_cst); f != n; f = finished_.load(std::memory_order_acquire)) {
      finished_.wait(f, std::memory_order_acquire);
    }
    owner_sleeping_.store(false, std::memory_order_relaxed);
  }
  for (Share& share : shares_) share.ticket.store(Ticket(gen, kClosed), std::memory_order_relaxed);
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void WorkerTeam::Finish(int count, int n) {
  if (finished_.fetch_add(count, std::memory_order_seq_cst) + count == n &&
      owner_sleeping_.load(std::memory_order_seq_cst)) {
    finished_.notify_one();
  }
}

bool WorkerTeam::DrainShare(int k, uint32_t gen, int n) {
  std::atomic<uint64_t>& ticket = shares_[k].ticket;
  const int threads = this->threads();
  // n was read before this share's ticket was known to be current; the exchange below checks that it was.
  const uint32_t end = static_cast<uint32_t>(ShareBegin(k + 1, n, threads));
  uint64_t t = ticket.load(std::memory_order_acquire);
  for (;;) {
    if (GenerationOf(t) != gen) return true;
    const uint32_t i = IndexOf(t);
    if (i >= end) return true;
    if (!ticket.compare_exchange_weak(t, t + 1, std::memory_order_acq_rel, std::memory_order_acquire)) continue;
    try {
      call_(body_, static_cast<int>(i));
      Finish(1, n);
    } catch (...) {
      if (!failed_.exchange(true, std::memory_order_relaxed)) error_ = std::current_exception();
      // Stop the handing out: the indices no one took yet count as finished, so the join still completes.
      int skipped = 0;
      for (int j = 0; j < threads; ++j) {
        std::atomic<uint64_t>& other = shares_[j].ticket;
        const uint32_t other_end = static_cast<uint32_t>(ShareBegin(j + 1, n, threads));
        for (uint64_t s = other.load(std::memory_order_acquire); GenerationOf(s) == gen && IndexOf(s) < other_end;) {
          if (other.compare_exchange_weak(s, Ticket(gen, other_end), std::memory_order_acq_rel)) {
            skipped += static_cast<int>(other_end - IndexOf(s));
            break;
          }
        }
      }
      Finish(1 + skipped, n);
      return false;
    }
    t = ticket.load(std::memory_order_acquire);
  }
}

void WorkerTeam::Drain(int self, uint32_t gen) {
  // The loop's n before any share is known to be of loop gen: see the top of this file.
  const int n = n_.load(std::memory_order_acquire);
  const int threads = this->threads();
  for (int j = 0; j < threads; ++j) {
    if (!DrainShare((self + j) % threads, gen, n)) return;
  }
}

void WorkerTeam::HelperLoop(int self) {
  uint32_t seen = 0;
  for (;;) {
    const auto moved = [&] { return generation_.load(std::memory_order_acquire) != seen; };
    if (!SpinFor(spin_, moved)) {
      sleepers_.fetch_add(1, std::memory_order_seq_cst);
      generation_.wait(seen, std::memory_order_seq_cst);
      sleepers_.fetch_sub(1, std::memory_order_relaxed);
    }
    // The generation first, then stop_: read the other way round, the destructor's bump could land in between and be
    // taken for a new loop, and the helper would sleep through the shutdown. Read this way, a bump that is seen
    // brings the store to stop_ before it with it (release / acquire).
    seen = generation_.load(std::memory_order_acquire);
    if (auto* hook = test_after_wake.load(std::memory_order_relaxed)) hook(generation_);
    if (stop_.load(std::memory_order_relaxed)) return;
    Drain(self, seen);
  }
}

}  // namespace gridppo::engine
