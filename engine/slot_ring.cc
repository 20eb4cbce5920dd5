// Slot state machine of the ring: FREE -> FILLING -> FULL -> IN_USE -> FREE, one atomic word per slot.
#include "engine/slot_ring.h"
#include "engine/check.h"

#include <stdexcept>
#include <string>

namespace gridppo::engine {

SlotRingProtocol::SlotRingProtocol(int ring_size, int writers) : writers_(writers) {
  if (ring_size < 1) {
    throw std::invalid_argument("slot ring ring_size must be >= 1 (got " + std::to_string(ring_size) + ")");
  }
  if (writers < 1) throw std::invalid_argument("slot ring writers must be >= 1 (got " + std::to_string(writers) + ")");
  slots_ = std::vector<Slot>(static_cast<size_t>(ring_size));
  for (int i = 0; i < ring_size; ++i) {
    slots_[i].word.store(Word(static_cast<uint64_t>(i), kFree), std::memory_order_relaxed);
    slots_[i].writers_left.store(writers, std::memory_order_relaxed);
  }
}

template <class Pred>
uint64_t SlotRingProtocol::WaitFor(const std::atomic<uint64_t>& word, Pred pred) {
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

bool SlotRingProtocol::BeginWrite(uint64_t seq) {
  Slot& slot = SlotFor(seq);
  const uint64_t free_word = Word(seq, kFree);
  const uint64_t filling_word = Word(seq, kFilling);
  uint64_t w = WaitFor(slot.word, [&](uint64_t v) { return v == free_word || v == filling_word; });
  if (w & kStopBit) return false;
  // Losing this race is fine: the winner has already moved the slot to FILLING for the same sequence.
  if (w == free_word) {
    slot.word.compare_exchange_strong(w, filling_word, std::memory_order_acq_rel, std::memory_order_acquire);
  }
  return true;
}

void SlotRingProtocol::EndWrite(uint64_t seq) {
  Slot& slot = SlotFor(seq);
  GRIDPPO_CHECK((slot.word.load() >> kSeqShift) == seq, "EndWrite for a slot this writer does not hold");
  if (slot.writers_left.fetch_sub(1, std::memory_order_acq_rel) == 1) {
    StoreKeepingStop(slot.word, Word(seq, kFull), kStopBit);
  }
}

bool SlotRingProtocol::Acquire(uint64_t seq) {
  Slot& slot = SlotFor(seq);
  const uint64_t full_word = Word(seq, kFull);
  const uint64_t w = WaitFor(slot.word, [&](uint64_t v) { return v == full_word; });
  if (w & kStopBit) return false;
  StoreKeepingStop(slot.word, Word(seq, kInUse), kStopBit);
  return true;
}

void SlotRingProtocol::Release(uint64_t seq) {
  Slot& slot = SlotFor(seq);
  GRIDPPO_CHECK((slot.word.load() & ~kStopBit) == Word(seq, kInUse), "Release of a slot the reader does not hold");
  // writers_left must be reset before the slot becomes visible as FREE, so the store below (release) orders it.
  slot.writers_left.store(writers_, std::memory_order_relaxed);
  StoreKeepingStop(slot.word, Word(seq + slots_.size(), kFree), kStopBit);
}

void SlotRingProtocol::Stop() {
  stopped_.store(true, std::memory_order_release);
  for (Slot& slot : slots_) {
    slot.word.fetch_or(kStopBit, std::memory_order_acq_rel);
    slot.word.notify_all();
  }
}

}  // namespace gridppo::engine
