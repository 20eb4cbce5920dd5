// Slot pool behind PolicyStore: pin-then-recheck on the reader side, pick-unpinned-non-latest on the writer side.
#include "ppo/policy_store.h"
#include "engine/check.h"

#include <cassert>
#include <cstring>
#include <stdexcept>
#include <string>

namespace gridppo::ppo {

PolicyStore::Snapshot& PolicyStore::Snapshot::operator=(Snapshot&& other) noexcept {
  if (this != &other) {
    Reset();
    pins_ = other.pins_;
    data_ = other.data_;
    version_ = other.version_;
    other.pins_ = nullptr;
    other.data_ = nullptr;
  }
  return *this;
}

void PolicyStore::Snapshot::Reset() {
  if (pins_ != nullptr) pins_->fetch_sub(1, std::memory_order_release);
  pins_ = nullptr;
  data_ = nullptr;
}

PolicyStore::PolicyStore(size_t n_params, int max_readers) : n_params_(n_params), slots_(max_readers + 2) {
  if (max_readers < 1) {
    throw std::invalid_argument("policy store max_readers must be >= 1 (got " + std::to_string(max_readers) + ")");
  }
  for (Slot& s : slots_) s.data = std::make_unique<float[]>(n_params);
}

void PolicyStore::Publish(const float* params, uint32_t version) {
  const int latest = latest_.load(std::memory_order_seq_cst);
  int target = -1;
  // With max_readers + 2 slots at least one is neither latest nor pinned; a pin seen here may be a reader that is
  // about to notice the slot is stale and back off, which only makes us skip that slot.
  for (int i = 0; i < static_cast<int>(slots_.size()); ++i) {
    if (i != latest && slots_[i].pins.load(std::memory_order_seq_cst) == 0) {
      target = i;
      break;
    }
  }
  GRIDPPO_CHECK(target >= 0, "more live snapshots than max_readers");
  Slot& slot = slots_[target];
  std::memcpy(slot.data.get(), params, n_params_ * sizeof(float));
  slot.version = version;
  latest_.store(target, std::memory_order_seq_cst);
  uint64_t w = state_.load(std::memory_order_relaxed);
  while (!state_.compare_exchange_weak(w, (static_cast<uint64_t>(version) << 1) | (w & 1), std::memory_order_seq_cst,
                                       std::memory_order_relaxed)) {
  }
  state_.notify_all();
}

PolicyStore::Snapshot PolicyStore::Acquire() {
  Snapshot snap;
  for (;;) {
    const int s = latest_.load(std::memory_order_seq_cst);
    if (s < 0) return snap;
    slots_[s].pins.fetch_add(1, std::memory_order_seq_cst);
    // The pin only protects the slot if it is still the latest after pinning: the writer never picks the latest.
    if (latest_.load(std::memory_order_seq_cst) == s) {
      snap.pins_ = &slots_[s].pins;
      snap.data_ = slots_[s].data.get();
      snap.version_ = slots_[s].version;
      return snap;
    }
    slots_[s].pins.fetch_sub(1, std::memory_order_release);
  }
}

bool PolicyStore::WaitForVersion(uint32_t version) const {
  for (;;) {
    const uint64_t w = state_.load(std::memory_order_acquire);
    if (w & 1) return false;
    if ((w >> 1) >= version && latest_.load(std::memory_order_acquire) >= 0) return true;
    state_.wait(w, std::memory_order_acquire);
  }
}

void PolicyStore::Stop() {
  state_.fetch_or(1, std::memory_order_acq_rel);
  state_.notify_all();
}

}  // namespace gridppo::ppo
