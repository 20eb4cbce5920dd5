// Slot ring: many writers -> slots -> one reader. Checks that every record arrives exactly once, untorn, across ring
// wrap-around, and that Stop() releases every waiter at any moment. Meant to run under TSan too. The payload is the
// test's own: the ring is generic in what a slot holds.
#include "engine/slot_ring.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

namespace gridppo::engine {
namespace {

struct TestShape {
  int n_steps = 0;
  int n_envs = 0;
  int obs_size = 0;
  int n_blocks = 1;
};

// A slot's payload: structure-of-arrays columns [n_steps][n_envs] plus the sequence its writers saw.
struct TestSlab {
  explicit TestSlab(const TestShape& s)
      : shape(s), raw_obs(static_cast<size_t>(s.n_steps) * s.n_envs * s.obs_size), action(Size(s)), reward(Size(s)),
        checksum(Size(s)) {}
  static size_t Size(const TestShape& s) { return static_cast<size_t>(s.n_steps) * s.n_envs; }
  size_t Index(int t, int env) const { return static_cast<size_t>(t) * shape.n_envs + env; }
  TestShape shape;
  std::atomic<uint64_t> sequence{0};
  std::vector<uint8_t> raw_obs, action;
  std::vector<double> reward;
  std::vector<uint32_t> checksum;
};
using TestRing = SlotRing<TestSlab>;

uint32_t Mix(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return static_cast<uint32_t>(x);
}

// A transition's payload is derived from its global id; its checksum covers every byte of the obs payload and the
// scalars, so a torn or stale write fails the check.
uint32_t Checksum(const uint8_t* raw_obs, int obs_size, uint8_t action, double reward) {
  uint64_t h = 1469598103934665603ULL;
  for (int k = 0; k < obs_size; ++k) h = (h ^ raw_obs[k]) * 1099511628211ULL;
  h = (h ^ action) * 1099511628211ULL;
  uint64_t r;
  std::memcpy(&r, &reward, sizeof r);
  return Mix(h ^ r);
}

void WriteTransition(TestSlab& slab, int t, int env, uint64_t id) {
  const int obs_size = slab.shape.obs_size;
  const size_t i = slab.Index(t, env);
  uint8_t* obs = &slab.raw_obs[i * obs_size];
  for (int k = 0; k < obs_size; ++k) obs[k] = static_cast<uint8_t>(Mix(id * 131 + k));
  slab.action[i] = static_cast<uint8_t>(id % 7);
  slab.reward[i] = static_cast<double>(id);
  slab.checksum[i] = Checksum(obs, obs_size, slab.action[i], slab.reward[i]);
}

struct StressResult {
  uint64_t transitions = 0;
  uint64_t bad_checksum = 0;
  uint64_t bad_id = 0;
  uint64_t bad_sequence = 0;
};

StressResult RunStress(const TestShape& shape, int ring_size, uint64_t slabs) {
  TestRing buffer(ring_size, shape.n_blocks, shape);
  const int envs_per_block = shape.n_envs / shape.n_blocks;
  std::vector<std::thread> writers;
  for (int b = 0; b < shape.n_blocks; ++b) {
    writers.emplace_back([&, b] {
      for (uint64_t seq = 0; seq < slabs; ++seq) {
        TestSlab* slab = buffer.BeginWrite(seq);
        if (slab == nullptr) return;
        slab->sequence.store(seq, std::memory_order_relaxed);
        for (int t = 0; t < shape.n_steps; ++t) {
          for (int e = b * envs_per_block; e < (b + 1) * envs_per_block; ++e) {
            WriteTransition(*slab, t, e, (seq * shape.n_steps + t) * shape.n_envs + e);
          }
        }
        buffer.EndWrite(seq);
      }
    });
  }
  StressResult result;
  for (uint64_t seq = 0; seq < slabs; ++seq) {
    TestSlab* slab = buffer.Acquire(seq);
    if (slab == nullptr) break;
    if (slab->sequence.load(std::memory_order_relaxed) != seq) ++result.bad_sequence;
    for (int t = 0; t < shape.n_steps; ++t) {
      for (int e = 0; e < shape.n_envs; ++e) {
        const size_t i = slab->Index(t, e);
        const uint64_t expected_id = (seq * shape.n_steps + t) * shape.n_envs + e;
        if (slab->reward[i] != static_cast<double>(expected_id)) ++result.bad_id;
        if (Checksum(&slab->raw_obs[i * shape.obs_size], shape.obs_size, slab->action[i], slab->reward[i]) !=
            slab->checksum[i]) {
          ++result.bad_checksum;
        }
        ++result.transitions;
      }
    }
    // Poison the slab so that a transition that is not rewritten before it is read again fails its id check.
    std::fill(slab->reward.begin(), slab->reward.end(), -1.0);
    buffer.Release(seq);
  }
  for (auto& w : writers) w.join();
  return result;
}

TEST(SlotRingTest, TenMillionTransitionsArriveExactlyOnceAcrossWrapAround) {
  const TestShape shape{.n_steps = 64, .n_envs = 256, .obs_size = 8, .n_blocks = 4};
  const uint64_t slabs = 10'000'000 / (64 * 256) + 1;  // 611 slabs through a ring of 3: ~200 wrap-arounds
  const StressResult r = RunStress(shape, 3, slabs);
  EXPECT_EQ(r.transitions, slabs * 64 * 256);
  EXPECT_GE(r.transitions, 10'000'000u);
  EXPECT_EQ(r.bad_id, 0u);
  EXPECT_EQ(r.bad_checksum, 0u);
  EXPECT_EQ(r.bad_sequence, 0u);
}

TEST(SlotRingTest, RingOfOneStillHandsOverEverySlab) {
  const TestShape shape{.n_steps = 4, .n_envs = 6, .obs_size = 147, .n_blocks = 3};
  const StressResult r = RunStress(shape, 1, 500);
  EXPECT_EQ(r.transitions, 500u * 4 * 6);
  EXPECT_EQ(r.bad_id + r.bad_checksum + r.bad_sequence, 0u);
}

TEST(SlotRingTest, SlotIsNotFullUntilEveryWriterHasEnded) {
  TestRing buffer(2, 2, TestShape{.n_steps = 2, .n_envs = 2, .obs_size = 1});
  ASSERT_NE(buffer.BeginWrite(0), nullptr);
  ASSERT_NE(buffer.BeginWrite(0), nullptr);
  buffer.EndWrite(0);
  std::atomic<bool> acquired{false};
  std::thread learner([&] {
    if (buffer.Acquire(0) != nullptr) acquired = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(acquired.load());
  buffer.EndWrite(0);
  learner.join();
  EXPECT_TRUE(acquired.load());
}

// Every thread blocked in the buffer returns within 1 s of Stop(), wherever it is waiting.
void ExpectJoinsWithinOneSecond(std::vector<std::thread>& threads, TestRing& buffer) {
  const auto start = std::chrono::steady_clock::now();
  buffer.Stop();
  for (auto& t : threads) t.join();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
}

TEST(SlotRingTest, StopWhileWritersWaitForAFreeSlot) {
  TestRing buffer(2, 2, TestShape{.n_steps = 1, .n_envs = 2, .obs_size = 1});
  std::vector<std::thread> threads;
  std::atomic<int> returned_null{0};
  for (int b = 0; b < 2; ++b) {
    threads.emplace_back([&] {
      for (uint64_t seq = 0;; ++seq) {  // the learner never consumes, so writers block on slab 2
        if (buffer.BeginWrite(seq) == nullptr) {
          ++returned_null;
          return;
        }
        buffer.EndWrite(seq);
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ExpectJoinsWithinOneSecond(threads, buffer);
  EXPECT_EQ(returned_null.load(), 2);
}

TEST(SlotRingTest, StopWhileTheReaderWaitsAndWritersAreMidSlot) {
  TestRing buffer(2, 2, TestShape{.n_steps = 1, .n_envs = 2, .obs_size = 1});
  ASSERT_NE(buffer.BeginWrite(0), nullptr);  // one block is mid-slab and never ends
  std::vector<std::thread> threads;
  std::atomic<bool> learner_null{false};
  threads.emplace_back([&] { learner_null = buffer.Acquire(0) == nullptr; });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ExpectJoinsWithinOneSecond(threads, buffer);
  EXPECT_TRUE(learner_null.load());
  EXPECT_EQ(buffer.BeginWrite(1), nullptr);
  EXPECT_EQ(buffer.Acquire(1), nullptr);
}

TEST(SlotRingTest, StopWhileTheReaderHoldsASlot) {
  TestRing buffer(1, 1, TestShape{.n_steps = 1, .n_envs = 1, .obs_size = 1});
  ASSERT_NE(buffer.BeginWrite(0), nullptr);
  buffer.EndWrite(0);
  ASSERT_NE(buffer.Acquire(0), nullptr);  // learner is "training" on slab 0
  std::vector<std::thread> threads;
  threads.emplace_back([&] { EXPECT_EQ(buffer.BeginWrite(1), nullptr); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ExpectJoinsWithinOneSecond(threads, buffer);
  buffer.Release(0);  // releasing after stop is harmless
  EXPECT_EQ(buffer.BeginWrite(1), nullptr);
}

TEST(SlotRingTest, BadSizesAreRejectedNamingTheField) {
  try {
    SlotRingProtocol ring(0, 1);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "slot ring ring_size must be >= 1 (got 0)");
  }
  EXPECT_THROW(SlotRingProtocol(2, 0), std::invalid_argument);
}

}  // namespace
}  // namespace gridppo::engine
