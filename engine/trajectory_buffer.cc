// Slab state machine of the trajectory buffer: FREE -> FILLING -> FULL -> IN_USE -> FREE, one atomic word per slot.
#include "engine/trajectory_buffer.h"
#include "engine/check.h"

#include <cassert>
#include <stdexcept>
#include <string>

namespace gridppo::engine {

TrajectorySlab::TrajectorySlab(const SlabShape& s) : shape(s) {
  const size_t n = static_cast<size_t>(s.n_steps) * s.n_envs;
  const size_t obs_n = n * s.obs_size;
  obs.resize(obs_n);
  raw_obs.resize(obs_n);
  action.resize(n);
  log_prob.resize(n);
  value.resize(n);
  reward.resize(n);
  terminated.resize(n);
  truncated.resize(n);
  episode_start.resize(n);
  bootstrap_value.resize(n);
  bonus.resize(n);
  policy_version.resize(n);
  episode_return.resize(n);
  episode_length.resize(n);
  last_obs.resize(static_cast<size_t>(s.n_envs) * s.obs_size);
  last_raw_obs.resize(static_cast<size_t>(s.n_envs) * s.obs_size);
  last_value.resize(s.n_envs);
  last_episode_start.resize(s.n_envs);
}

TrajectoryBuffer::TrajectoryBuffer(const SlabShape& shape, int ring_size) : shape_(shape) {
  if (shape.n_steps < 1 || shape.n_envs < 1 || shape.obs_size < 1 || shape.n_blocks < 1) {
    throw std::invalid_argument("trajectory buffer shape must be positive (got n_steps " +
                                std::to_string(shape.n_steps) + ", n_envs " + std::to_string(shape.n_envs) +
                                ", obs_size " + std::to_string(shape.obs_size) + ", n_blocks " +
                                std::to_string(shape.n_blocks) + ")");
  }
  if (ring_size < 1) {
    throw std::invalid_argument("trajectory buffer ring_size must be >= 1 (got " + std::to_string(ring_size) + ")");
  }
  slots_.reserve(ring_size);
  for (int i = 0; i < ring_size; ++i) {
    auto slot = std::make_unique<Slot>(shape);
    slot->word.store(Word(static_cast<uint64_t>(i), kFree), std::memory_order_relaxed);
    slot->blocks_left.store(shape.n_blocks, std::memory_order_relaxed);
    slots_.push_back(std::move(slot));
  }
}

template <class Pred>
uint64_t TrajectoryBuffer::WaitFor(const std::atomic<uint64_t>& word, Pred pred) {
  uint64_t w = word.load(std::memory_order_acquire);
  while (!(w & kStopBit) && !pred(w)) {
    word.wait(w, std::memory_order_acquire);
    w = word.load(std::memory_order_acquire);
  }
  return w;
}

namespace {
// Stores `value` into `word` but keeps a stop bit that Stop() may have set concurrently.
void StoreKeepingStop(std::atomic<uint64_t>& word, uint64_t value, uint64_t stop_bit) {
  uint64_t w = word.load(std::memory_order_relaxed);
  while (!word.compare_exchange_weak(w, value | (w & stop_bit), std::memory_order_release,
                                     std::memory_order_relaxed)) {
  }
  word.notify_all();
}
}  // namespace

TrajectorySlab* TrajectoryBuffer::BeginBlock(uint64_t seq) {
  Slot& slot = SlotFor(seq);
  const uint64_t free_word = Word(seq, kFree);
  const uint64_t filling_word = Word(seq, kFilling);
  uint64_t w = WaitFor(slot.word, [&](uint64_t v) { return v == free_word || v == filling_word; });
  if (w & kStopBit) return nullptr;
  if (w == free_word) {
    // Losing this race is fine: the winner has already moved the slot to FILLING for the same sequence. The winner's
    // header write reaches the learner through the release chain of blocks_left and the FULL store.
    if (slot.word.compare_exchange_strong(w, filling_word, std::memory_order_acq_rel, std::memory_order_acquire)) {
      slot.slab.sequence = seq;
    }
  }
  return &slot.slab;
}

void TrajectoryBuffer::EndBlock(uint64_t seq) {
  Slot& slot = SlotFor(seq);
  GRIDPPO_CHECK((slot.word.load() >> kSeqShift) == seq, "EndBlock for a slab this writer does not hold");
  if (slot.blocks_left.fetch_sub(1, std::memory_order_acq_rel) == 1) {
    StoreKeepingStop(slot.word, Word(seq, kFull), kStopBit);
  }
}

TrajectorySlab* TrajectoryBuffer::Acquire(uint64_t seq) {
  Slot& slot = SlotFor(seq);
  const uint64_t full_word = Word(seq, kFull);
  const uint64_t w = WaitFor(slot.word, [&](uint64_t v) { return v == full_word; });
  if (w & kStopBit) return nullptr;
  StoreKeepingStop(slot.word, Word(seq, kInUse), kStopBit);
  return &slot.slab;
}

void TrajectoryBuffer::Release(uint64_t seq) {
  Slot& slot = SlotFor(seq);
  GRIDPPO_CHECK((slot.word.load() & ~kStopBit) == Word(seq, kInUse),
                "Release of a slab the learner does not hold");
  // blocks_left must be reset before the slot becomes visible as FREE, so the store below (release) orders it.
  slot.blocks_left.store(shape_.n_blocks, std::memory_order_relaxed);
  StoreKeepingStop(slot.word, Word(seq + slots_.size(), kFree), kStopBit);
}

void TrajectoryBuffer::Stop() {
  stopped_.store(true, std::memory_order_release);
  for (auto& slot : slots_) {
    slot->word.fetch_or(kStopBit, std::memory_order_acq_rel);
    slot->word.notify_all();
  }
}

}  // namespace gridppo::engine
