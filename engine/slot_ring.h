// A lock-free ring of preallocated slots between writers and one reader, generic in what a slot holds.
//
//   writers --(BeginWrite: wait for FREE, first one moves it to FILLING)--> write their part --(EndWrite, the last
//   of `writers` publishes FULL, release)--> reader --(Acquire: atomic wait for FULL, acquire)--> IN_USE
//   --(Release)--> FREE as sequence + ring size --> writers
//
// Slot `seq` always lives in slot `seq % ring_size`. A slot's state and the sequence it holds share one atomic word,
// so a waiter can never confuse slot 7 with slot 7 + ring_size, and shutdown is a single bit that every waiter sees.
// The ring knows nothing of the payload: its owner gives the schema each slot's payload is built from (as EnvPool's
// state buffer is sized from the env spec), so the columns a slot carries belong to the layer that defines them.
//
// Threading: BeginWrite/EndWrite from any number of writer threads (each writer at most once per sequence);
// Acquire/Release from exactly one reader thread; Stop from any thread, at any moment. Whoever holds a slot (a
// writer between BeginWrite and EndWrite, the reader between Acquire and Release) may touch its payload; nobody else.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace gridppo::engine {

// The slot states, without a payload: everything here is the protocol.
class SlotRingProtocol {
 public:
  // Throws std::invalid_argument unless ring_size >= 1 and writers >= 1.
  SlotRingProtocol(int ring_size, int writers);
  SlotRingProtocol(const SlotRingProtocol&) = delete;
  SlotRingProtocol& operator=(const SlotRingProtocol&) = delete;

  // Waits until sequence `seq` may be written; false once stopped.
  bool BeginWrite(uint64_t seq);
  // This writer is done with `seq`; the last of `writers` publishes it as FULL (release).
  void EndWrite(uint64_t seq);
  // Waits (atomic wait, no spin, no mutex) until `seq` is FULL; false once stopped.
  bool Acquire(uint64_t seq);
  // Hands `seq` back to the writers as `seq + ring_size`.
  void Release(uint64_t seq);

  // Wakes every waiter on both sides; all later calls return false at once. Idempotent.
  void Stop();
  bool stopped() const { return stopped_.load(std::memory_order_acquire); }

  int ring_size() const { return static_cast<int>(slots_.size()); }
  int SlotOf(uint64_t seq) const { return static_cast<int>(seq % slots_.size()); }

 private:
  enum State : uint64_t { kFree = 0, kFilling = 1, kFull = 2, kInUse = 3 };
  static constexpr uint64_t kStopBit = 4;
  static constexpr int kSeqShift = 3;
  static constexpr uint64_t Word(uint64_t seq, State s) { return (seq << kSeqShift) | s; }

  struct alignas(64) Slot {
    std::atomic<uint64_t> word{0};
    std::atomic<int> writers_left{0};
  };

  // Waits until `pred(word)` holds or the stop bit is set; returns the word seen (with the stop bit if stopped).
  template <class Pred>
  static uint64_t WaitFor(const std::atomic<uint64_t>& word, Pred pred);

  Slot& SlotFor(uint64_t seq) { return slots_[seq % slots_.size()]; }

  int writers_;
  std::vector<Slot> slots_;
  std::atomic<bool> stopped_{false};
};

// The protocol plus one payload per slot, each built from the same schema: Payload(schema).
template <class Payload>
class SlotRing {
 public:
  template <class Schema>
  SlotRing(int ring_size, int writers, const Schema& schema) : protocol_(ring_size, writers) {
    payloads_.reserve(ring_size);
    for (int i = 0; i < ring_size; ++i) payloads_.push_back(std::make_unique<Payload>(schema));
  }

  // The payload of `seq`, or nullptr once stopped. The same protocol as SlotRingProtocol.
  Payload* BeginWrite(uint64_t seq) {
    return protocol_.BeginWrite(seq) ? payloads_[protocol_.SlotOf(seq)].get() : nullptr;
  }
  void EndWrite(uint64_t seq) { protocol_.EndWrite(seq); }
  Payload* Acquire(uint64_t seq) { return protocol_.Acquire(seq) ? payloads_[protocol_.SlotOf(seq)].get() : nullptr; }
  void Release(uint64_t seq) { protocol_.Release(seq); }
  void Stop() { protocol_.Stop(); }
  bool stopped() const { return protocol_.stopped(); }
  int ring_size() const { return protocol_.ring_size(); }

 private:
  SlotRingProtocol protocol_;
  std::vector<std::unique_ptr<Payload>> payloads_;
};

}  // namespace gridppo::engine
