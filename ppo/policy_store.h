// Versioned policy publication from the learner to the actors.
//
//   learner: Publish(weights, version) --copy into a slot nobody reads--> latest = slot (seq_cst)
//   actors:  Acquire() --pin latest slot, re-check--> read weights for a whole slab --> Snapshot destructor unpins
//
// A pool of max_readers + 2 slots, each with a reader count: the writer only ever fills a slot that is neither the
// latest nor pinned, so a reader never sees a torn set of weights and neither side takes a lock.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace gridppo::ppo {

// Threading contract: Publish and Stop from the single learner thread (Stop may also come from any thread);
// Acquire, WaitForVersion and latest_version from any number of actor threads, at most max_readers snapshots alive
// at once.
class PolicyStore {
 public:
  // A pinned, immutable view of one published version. Move-only; unpins on destruction.
  class Snapshot {
   public:
    Snapshot() = default;
    Snapshot(Snapshot&& other) noexcept { *this = std::move(other); }
    Snapshot& operator=(Snapshot&& other) noexcept;
    Snapshot(const Snapshot&) = delete;
    Snapshot& operator=(const Snapshot&) = delete;
    ~Snapshot() { Reset(); }

    const float* data() const { return data_; }
    uint32_t version() const { return version_; }
    explicit operator bool() const { return data_ != nullptr; }
    void Reset();

   private:
    friend class PolicyStore;
    std::atomic<int>* pins_ = nullptr;
    const float* data_ = nullptr;
    uint32_t version_ = 0;
  };

  PolicyStore(size_t n_params, int max_readers);

  void Publish(const float* params, uint32_t version);
  // The newest published version, pinned. Empty before the first Publish.
  Snapshot Acquire();
  uint32_t latest_version() const { return static_cast<uint32_t>(state_.load(std::memory_order_acquire) >> 1); }
  // Blocks (atomic wait) until a version >= `version` is published; false if stopped first.
  bool WaitForVersion(uint32_t version) const;
  void Stop();

  size_t n_params() const { return n_params_; }

 private:
  struct alignas(64) Slot {
    std::atomic<int> pins{0};
    uint32_t version = 0;  // written before the slot is published, read only while pinned
    std::unique_ptr<float[]> data;
  };

  size_t n_params_;
  std::vector<Slot> slots_;
  std::atomic<int> latest_{-1};
  // (latest version << 1) | stopped: one word, so that both a new version and Stop() wake WaitForVersion.
  std::atomic<uint64_t> state_{0};
};

}  // namespace gridppo::ppo
