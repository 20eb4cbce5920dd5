// The lock-free trajectory buffer between the actors and the learner.
//
//   actor blocks --(each writes the columns of its own envs)--> slab FILLING --(last block, release)--> FULL
//   learner --(atomic wait for FULL, acquire)--> IN_USE --(Release)--> FREE, sequence += ring size --> actors
//
// A ring of preallocated slabs; each slab holds n_steps x n_envs transitions in structure-of-arrays layout, so an actor
// block writes straight into its slice of every column and the learner reads whole columns. Slab `seq` always lives in
// slot `seq % ring_size`. A slot's state and the sequence it holds share one atomic word, so a waiter can never confuse
// slab 7 with slab 7 + ring_size, and shutdown is a single bit that every waiter sees.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace gridppo::engine {

struct SlabShape {
  int n_steps = 0;
  int n_envs = 0;
  int obs_size = 0;
  int n_blocks = 1;  // writers per slab: the slab is full when this many EndBlock calls have been made
};

// One slab's columns. Per-transition columns are [n_steps][n_envs] (index Index(t, env)); obs columns are
// [n_steps][n_envs][obs_size]. `last_*` describe the state after the slab's final step, which GAE needs to bootstrap.
// Whoever holds the slab (a writer between BeginBlock/EndBlock for its own envs, or the learner between
// Acquire/Release) may touch it; nobody else.
struct TrajectorySlab {
  explicit TrajectorySlab(const SlabShape& shape);

  SlabShape shape;
  uint64_t sequence = 0;

  std::vector<float> obs;               // policy input (normalized) the action was chosen from
  std::vector<uint8_t> raw_obs;         // the engine's obs, for running statistics
  std::vector<uint8_t> action;
  std::vector<float> log_prob;          // behaviour policy's log-prob of `action`
  std::vector<float> value;             // behaviour value estimate V(obs)
  std::vector<double> reward;           // raw environment reward
  std::vector<uint8_t> terminated;
  std::vector<uint8_t> truncated;
  std::vector<uint8_t> episode_start;   // obs is the first of an episode
  std::vector<float> bootstrap_value;   // V(terminal obs) where truncated and not terminated, else 0
  std::vector<float> bonus;             // unscaled exploration bonus of obs (0 when no bonus is computed)
  std::vector<uint32_t> policy_version; // version of the weights that chose `action`
  std::vector<double> episode_return;   // undiscounted return of the episode this step ended, else 0
  std::vector<int32_t> episode_length;  // length of the episode this step ended, else 0

  std::vector<float> last_obs;          // [n_envs][obs_size]
  std::vector<uint8_t> last_raw_obs;    // [n_envs][obs_size]
  std::vector<float> last_value;        // [n_envs] V(last_obs)
  std::vector<uint8_t> last_episode_start;  // [n_envs] the final step ended an episode

  size_t Index(int t, int env) const { return static_cast<size_t>(t) * shape.n_envs + env; }
  size_t transitions() const { return static_cast<size_t>(shape.n_steps) * shape.n_envs; }
};

// Threading contract: BeginBlock/EndBlock may be called from any number of actor threads (each block index at most
// once per slab); Acquire/Release from exactly one learner thread; Stop from any thread, at any moment.
class TrajectoryBuffer {
 public:
  TrajectoryBuffer(const SlabShape& shape, int ring_size);
  TrajectoryBuffer(const TrajectoryBuffer&) = delete;
  TrajectoryBuffer& operator=(const TrajectoryBuffer&) = delete;

  // Waits until slab `seq` may be written, then returns it; nullptr once stopped. The first writer to arrive moves the
  // slot from FREE to FILLING.
  TrajectorySlab* BeginBlock(uint64_t seq);
  // This writer is done with slab `seq`; the last of shape.n_blocks writers publishes it as FULL (release).
  void EndBlock(uint64_t seq);

  // Waits (atomic wait, no spin, no mutex) until slab `seq` is FULL; nullptr once stopped.
  TrajectorySlab* Acquire(uint64_t seq);
  // Hands slab `seq` back to the writers as slab `seq + ring_size`.
  void Release(uint64_t seq);

  // Wakes every waiter on both sides; all later calls return nullptr at once. Idempotent.
  void Stop();
  bool stopped() const { return stopped_.load(std::memory_order_acquire); }

  int ring_size() const { return static_cast<int>(slots_.size()); }
  const SlabShape& shape() const { return shape_; }

 private:
  enum State : uint64_t { kFree = 0, kFilling = 1, kFull = 2, kInUse = 3 };
  static constexpr uint64_t kStateMask = 3;
  static constexpr uint64_t kStopBit = 4;
  static constexpr int kSeqShift = 3;
  static constexpr uint64_t Word(uint64_t seq, State s) { return (seq << kSeqShift) | s; }

  struct alignas(64) Slot {
    explicit Slot(const SlabShape& shape) : slab(shape) {}
    std::atomic<uint64_t> word{0};
    std::atomic<int> blocks_left{0};
    TrajectorySlab slab;
  };

  // Waits until `pred(word)` holds or the stop bit is set; returns the word seen (with the stop bit if stopped).
  template <class Pred>
  static uint64_t WaitFor(const std::atomic<uint64_t>& word, Pred pred);

  Slot& SlotFor(uint64_t seq) { return *slots_[seq % slots_.size()]; }

  SlabShape shape_;
  std::vector<std::unique_ptr<Slot>> slots_;
  std::atomic<bool> stopped_{false};
};

}  // namespace gridppo::engine
