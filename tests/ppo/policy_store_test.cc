// VersionedStore: one learner publishing versions while actors read; every snapshot must be one whole version.
// The values here are plain float vectors (the store is generic); the learner publishes Policy values.
#include "ppo/policy_store.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

namespace gridppo::ppo {
namespace {

using Weights = std::vector<float>;
using Store = VersionedStore<Weights>;

// Weights of version v: every entry is a function of (v, index), and the last entry is the sum of the others, so a
// snapshot mixing two versions fails both checks.
void FillWeights(std::vector<float>& w, uint32_t v) {
  double sum = 0;
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    w[i] = static_cast<float>((v * 7919u + i * 31u) % 1000u);
    sum += w[i];
  }
  w.back() = static_cast<float>(sum);
}

bool SnapshotIsWhole(const float* w, size_t n, uint32_t v) {
  double sum = 0;
  for (size_t i = 0; i + 1 < n; ++i) {
    if (w[i] != static_cast<float>((v * 7919u + i * 31u) % 1000u)) return false;
    sum += w[i];
  }
  return w[n - 1] == static_cast<float>(sum);
}

TEST(VersionedStoreTest, EmptyBeforeFirstPublish) {
  Store store(Weights(4), 1);
  EXPECT_FALSE(store.Acquire());
}

TEST(VersionedStoreTest, SnapshotsAreNeverTornUnderConcurrentPublishing) {
  constexpr size_t kParams = 4096;
  constexpr int kReaders = 3;
  constexpr uint32_t kVersions = 3000;
  Store store(Weights(kParams), kReaders);
  std::vector<float> w(kParams);
  FillWeights(w, 0);
  store.Publish(w, 0);
  std::atomic<bool> done{false};
  std::atomic<uint64_t> torn{0}, reads{0}, went_backwards{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < kReaders; ++r) {
    readers.emplace_back([&] {
      uint32_t last = 0;
      while (!done.load(std::memory_order_acquire)) {
        Store::Snapshot snap = store.Acquire();
        if (!SnapshotIsWhole(snap->data(), kParams, snap.version())) ++torn;
        if (snap.version() < last) ++went_backwards;
        last = snap.version();
        ++reads;
      }
    });
  }
  for (uint32_t v = 1; v <= kVersions; ++v) {
    FillWeights(w, v);
    store.Publish(w, v);
  }
  done = true;
  for (auto& t : readers) t.join();
  EXPECT_EQ(torn.load(), 0u);
  EXPECT_EQ(went_backwards.load(), 0u);
  EXPECT_GT(reads.load(), 0u);
  EXPECT_EQ(store.latest_version(), kVersions);
}

TEST(VersionedStoreTest, PinnedSnapshotSurvivesLaterPublishes) {
  Store store(Weights(8), 1);
  std::vector<float> w(8);
  FillWeights(w, 1);
  store.Publish(w, 1);
  Store::Snapshot held = store.Acquire();
  for (uint32_t v = 2; v < 50; ++v) {
    FillWeights(w, v);
    store.Publish(w, v);
  }
  EXPECT_EQ(held.version(), 1u);
  EXPECT_TRUE(SnapshotIsWhole(held->data(), 8, 1));
  EXPECT_EQ(store.Acquire().version(), 49u);
}

TEST(VersionedStoreTest, WaitForVersionWakesOnPublishAndOnStop) {
  Store store(Weights(2), 1);
  std::vector<float> w(2, 0.0f);
  std::atomic<int> result{-1};
  std::thread waiter([&] { result = store.WaitForVersion(3) ? 1 : 0; });
  store.Publish(w, 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(result.load(), -1);
  store.Publish(w, 3);
  waiter.join();
  EXPECT_EQ(result.load(), 1);

  std::thread stopped_waiter([&] { result = store.WaitForVersion(100) ? 1 : 0; });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto start = std::chrono::steady_clock::now();
  store.Stop();
  stopped_waiter.join();
  EXPECT_EQ(result.load(), 0);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
}

}  // namespace
}  // namespace gridppo::ppo
