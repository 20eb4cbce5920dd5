// Slot pool behind VersionedStore: pin-then-recheck on the reader side, pick-unpinned-non-latest on the writer side.
#include "ppo/policy_store.h"
#include "engine/check.h"

#include <stdexcept>
#include <string>

namespace gridppo::ppo {

VersionProtocol::VersionProtocol(int max_readers) {
  if (max_readers < 1) {
    throw std::invalid_argument("policy store max_readers must be >= 1 (got " + std::to_string(max_readers) + ")");
  }
  slots_ = std::vector<Slot>(static_cast<size_t>(max_readers) + 2);
}

int VersionProtocol::BeginPublish() const {
  const int latest = latest_.load(std::memory_order_seq_cst);
  // With max_readers + 2 slots at least one is neither latest nor pinned; a pin seen here may be a reader that is
  // about to notice the slot is stale and back off, which only makes us skip that slot.
  for (int i = 0; i < static_cast<int>(slots_.size()); ++i) {
    if (i != latest && slots_[i].pins.load(std::memory_order_seq_cst) == 0) return i;
  }
  GRIDPPO_CHECK(false, "more live snapshots than max_readers");
  return -1;
}

void VersionProtocol::EndPublish(int slot, uint32_t version) {
  slots_[slot].version = version;
  latest_.store(slot, std::memory_order_seq_cst);
  uint64_t w = state_.load(std::memory_order_relaxed);
  while (!state_.compare_exchange_weak(w, (static_cast<uint64_t>(version) << 1) | (w & 1), std::memory_order_seq_cst,
                                       std::memory_order_relaxed)) {
  }
  state_.notify_all();
}

int VersionProtocol::Pin(uint32_t* version) {
  for (;;) {
    const int s = latest_.load(std::memory_order_seq_cst);
    if (s < 0) return -1;
    slots_[s].pins.fetch_add(1, std::memory_order_seq_cst);
    // The pin only protects the slot if it is still the latest after pinning: the writer never picks the latest.
    if (latest_.load(std::memory_order_seq_cst) == s) {
      *version = slots_[s].version;
      return s;
    }
    slots_[s].pins.fetch_sub(1, std::memory_order_release);
  }
}

void VersionProtocol::Unpin(int slot) { slots_[slot].pins.fetch_sub(1, std::memory_order_release); }

bool VersionProtocol::WaitForVersion(uint32_t version) const {
  for (;;) {
    const uint64_t w = state_.load(std::memory_order_acquire);
    if (w & 1) return false;
    if ((w >> 1) >= version && latest_.load(std::memory_order_acquire) >= 0) return true;
    state_.wait(w, std::memory_order_acquire);
  }
}

void VersionProtocol::Stop() {
  state_.fetch_or(1, std::memory_order_acq_rel);
  state_.notify_all();
}

}  // namespace gridppo::ppo
