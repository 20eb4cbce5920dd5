// Versioned publication from the learner to the actors, generic in what a version holds (a Policy, in practice).
//
//   learner: Publish(value, version) --copy into a slot nobody reads--> latest = slot (seq_cst)
//   actors:  Acquire() --pin latest slot, re-check--> read the value for a whole slab --> Snapshot destructor unpins
//
// A pool of max_readers + 2 slots, each with a reader count: the writer only ever fills a slot that is neither the
// latest nor pinned, so a reader never sees a torn value and neither side takes a lock. The values are copy-assigned
// into preallocated slots, so a value type whose buffers keep their size (Policy's) never allocates after the first
// publication.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

namespace gridppo::ppo {

// The slot protocol, without the values. Threading: BeginPublish/EndPublish and Stop from the single learner thread
// (Stop may also come from any thread); Pin, Unpin, WaitForVersion and latest_version from any number of actor
// threads, at most max_readers pins alive at once.
class VersionProtocol {
 public:
  // Throws std::invalid_argument unless max_readers >= 1.
  explicit VersionProtocol(int max_readers);
  VersionProtocol(const VersionProtocol&) = delete;
  VersionProtocol& operator=(const VersionProtocol&) = delete;

  int slots() const { return static_cast<int>(slots_.size()); }
  // A slot that is neither the latest nor pinned; write its value, then EndPublish.
  int BeginPublish() const;
  void EndPublish(int slot, uint32_t version);
  // Pins the latest slot and returns it (its version in *version); -1 before the first publication.
  int Pin(uint32_t* version);
  void Unpin(int slot);
  uint32_t latest_version() const { return static_cast<uint32_t>(state_.load(std::memory_order_acquire) >> 1); }
  // Blocks (atomic wait) until a version >= `version` is published; false if stopped first.
  bool WaitForVersion(uint32_t version) const;
  void Stop();

 private:
  struct alignas(64) Slot {
    std::atomic<int> pins{0};
    uint32_t version = 0;  // written before the slot is published, read only while pinned
  };

  std::vector<Slot> slots_;
  std::atomic<int> latest_{-1};
  // (latest version << 1) | stopped: one word, so that both a new version and Stop() wake WaitForVersion.
  std::atomic<uint64_t> state_{0};
};

// Threading: as VersionProtocol; Publish is the writer side, Acquire the reader side.
template <class T>
class VersionedStore {
 public:
  // A pinned, immutable view of one published version. Move-only; unpins on destruction.
  class Snapshot {
   public:
    Snapshot() = default;
    Snapshot(Snapshot&& other) noexcept { *this = std::move(other); }
    Snapshot& operator=(Snapshot&& other) noexcept {
      if (this != &other) {
        Reset();
        store_ = other.store_, slot_ = other.slot_, version_ = other.version_;
        other.store_ = nullptr;
      }
      return *this;
    }
    Snapshot(const Snapshot&) = delete;
    Snapshot& operator=(const Snapshot&) = delete;
    ~Snapshot() { Reset(); }

    const T& operator*() const { return store_->values_[slot_]; }
    const T* operator->() const { return &store_->values_[slot_]; }
    uint32_t version() const { return version_; }
    explicit operator bool() const { return store_ != nullptr; }
    void Reset() {
      if (store_ != nullptr) store_->protocol_.Unpin(slot_);
      store_ = nullptr;
    }

   private:
    friend class VersionedStore;
    VersionedStore* store_ = nullptr;
    int slot_ = 0;
    uint32_t version_ = 0;
  };

  // Every slot starts as a copy of `prototype`, so publishing same-shaped values reuses its buffers.
  VersionedStore(const T& prototype, int max_readers)
      : protocol_(max_readers), values_(static_cast<size_t>(protocol_.slots()), prototype) {}

  void Publish(const T& value, uint32_t version) {
    const int slot = protocol_.BeginPublish();
    values_[slot] = value;
    protocol_.EndPublish(slot, version);
  }
  // The newest published version, pinned. Empty before the first Publish.
  Snapshot Acquire() {
    Snapshot snap;
    uint32_t version = 0;
    const int slot = protocol_.Pin(&version);
    if (slot >= 0) snap.store_ = this, snap.slot_ = slot, snap.version_ = version;
    return snap;
  }
  uint32_t latest_version() const { return protocol_.latest_version(); }
  bool WaitForVersion(uint32_t version) const { return protocol_.WaitForVersion(version); }
  void Stop() { protocol_.Stop(); }

 private:
  VersionProtocol protocol_;
  std::vector<T> values_;
};

}  // namespace gridppo::ppo
