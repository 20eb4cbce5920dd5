// Cell kernel: object rules on hand-made layouts (the corner cases the golden traces reach only by chance), and for
// every Minigrid task determinism across thread counts and block sizes, bit-exact resume, and the memory budget.
#include "engine/cell_kernel.h"

#include <gtest/gtest.h>

#include <Random123/philox.h>

#include <cstring>
#include <vector>

#include "engine/actions.h"
#include "engine/batched_env.h"
#include "engine/parallel_for.h"
#include "engine/cell.h"

namespace gridppo::engine {
namespace {

constexpr Task kCellTasks[] = {Task::kEmpty8, Task::kFourRooms, Task::kSimpleCrossingS9N1, Task::kLavaGapS7,
                               Task::kDoorKey8};

EnvConfig TaskConfig(Task t) {
  EnvConfig c;
  c.task = t;
  return c;
}

// Test-local action stream (not a production domain).
std::vector<uint8_t> KernelRandomActions(int n, uint64_t t) {
  std::vector<uint8_t> a(n);
  r123::Philox4x32 rng;
  for (int e = 0; e < n; ++e) {
    const auto w = rng({{static_cast<uint32_t>(t), static_cast<uint32_t>(e), 78, 0}}, {{3, 4}});
    a[e] = static_cast<uint8_t>(w[0] % kNumActions);
  }
  return a;
}

// A DoorKey-like 8x8 room: agent at (2,2) facing right, with `front` at (3,2).
struct Room {
  explicit Room(uint8_t front) : env(TaskConfig(Task::kDoorKey8), 1, 0) {
    TaskLayout l = BorderedTaskLayout(8);
    l.agent_x = 2;
    l.agent_y = 2;
    l.Set(3, 2, front);
    l.Set(2, 3, KeyCell(kColorRed));  // below the agent
    l.Set(6, 6, kCellGoal);
    env.SetTaskLayout(0, l);
  }
  void Do(uint8_t a) { env.Step(std::span<const uint8_t>(&a, 1)); }
  uint8_t Front() const { return env.task_layout(0).At(3, 2); }
  BatchedEnv env;
};

TEST(CellKernel, LockedDoorOpensOnlyWithAKeyOfItsColour) {
  Room r(DoorCell(kColorYellow, kDoorLocked));
  r.Do(kToggle);
  EXPECT_EQ(r.Front(), DoorCell(kColorYellow, kDoorLocked));
  r.Do(kForward);
  EXPECT_EQ(r.env.agent_x(0), 2);  // locked blocks
  r.Do(kRight);                     // face the red key
  r.Do(kPickup);
  EXPECT_EQ(r.env.carrying(0), KeyCell(kColorRed));
  r.Do(kLeft);
  r.Do(kToggle);  // a red key does not open a yellow door
  EXPECT_EQ(r.Front(), DoorCell(kColorYellow, kDoorLocked));
  // The carried key shows in the own view cell.
  const auto obs = r.env.obs(0);
  EXPECT_EQ(obs[(3 * 7 + 6) * 3], kObjKey);
  EXPECT_EQ(obs[(3 * 7 + 6) * 3 + 1], kColorRed);
}

TEST(CellKernel, MatchingKeyUnlocksAndOpensInOneToggleAndIsKept) {
  Room r(DoorCell(kColorRed, kDoorLocked));
  r.Do(kRight);
  r.Do(kPickup);
  r.Do(kPickup);  // already carrying: nothing
  EXPECT_EQ(r.env.carrying(0), KeyCell(kColorRed));
  r.Do(kLeft);
  r.Do(kToggle);
  EXPECT_EQ(r.Front(), DoorCell(kColorRed, kDoorOpen));
  EXPECT_EQ(r.env.carrying(0), KeyCell(kColorRed));
  r.Do(kToggle);
  EXPECT_EQ(r.Front(), DoorCell(kColorRed, kDoorClosed));
  r.Do(kForward);
  EXPECT_EQ(r.env.agent_x(0), 2);  // closed blocks
  r.Do(kToggle);
  r.Do(kForward);
  EXPECT_EQ(r.env.agent_x(0), 3);  // on the open door
  r.Do(kDrop);                     // onto the empty (4,2)
  EXPECT_EQ(r.env.carrying(0), kCellEmpty);
  EXPECT_EQ(r.env.task_layout(0).At(4, 2), KeyCell(kColorRed));
}

TEST(CellKernel, DropOnlyOntoEmptyCellsAndLavaEndsWithoutReward) {
  Room r(kCellLava);
  r.Do(kRight);
  r.Do(kPickup);
  r.Do(kLeft);
  r.Do(kDrop);  // onto lava: refused
  EXPECT_EQ(r.env.carrying(0), KeyCell(kColorRed));
  EXPECT_EQ(r.Front(), kCellLava);
  r.Do(kPickup);  // lava cannot be picked up
  r.Do(kToggle);
  EXPECT_EQ(r.Front(), kCellLava);
  r.Do(kForward);
  EXPECT_TRUE(r.env.terminated()[0]);
  EXPECT_EQ(r.env.reward()[0], 0.0);
  EXPECT_EQ(r.env.episode_return()[0], 0.0);
  EXPECT_EQ(r.env.episode_length()[0], 7);
}

uint64_t KernelRunHash(const EnvConfig& c, int n, int block, int threads, int steps) {
  WorkerArena arena(threads);  // the seam the engine loops on, so TSan builds honour the thread count
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* p, size_t bytes) {
    const auto* b = static_cast<const uint8_t*>(p);
    for (size_t i = 0; i < bytes; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  arena.Execute([&] {
    BatchedEnv env(c, n, 99, block);
    mix(env.obs().data(), env.obs().size());
    for (int t = 0; t < steps; ++t) {
      env.Step(KernelRandomActions(n, t));
      mix(env.obs().data(), env.obs().size());
      mix(env.reward().data(), env.reward().size_bytes());
      mix(env.terminated().data(), n);
      mix(env.truncated().data(), n);
    }
  });
  return h;
}

TEST(CellKernel, SameStreamAcrossThreadsAndBlockSizes) {
  for (Task t : kCellTasks) {
    EnvConfig c = TaskConfig(t);
    c.max_steps = 30;  // many auto-resets
    const uint64_t base = KernelRunHash(c, 300, 256, 1, 90);
    EXPECT_EQ(KernelRunHash(c, 300, 256, 2, 90), base) << TaskName(t);
    EXPECT_EQ(KernelRunHash(c, 300, 7, 2, 90), base) << TaskName(t);
    EXPECT_EQ(KernelRunHash(c, 300, 1000, 1, 90), base) << TaskName(t);
    c.max_steps = 31;
    EXPECT_NE(KernelRunHash(c, 300, 256, 1, 90), base) << TaskName(t);
  }
}

TEST(CellKernel, ExportedStateResumesBitExactly) {
  const EnvConfig c = TaskConfig(Task::kDoorKey8);
  BatchedEnv a(c, 40, 5, 16);
  for (int t = 0; t < 200; ++t) a.Step(KernelRandomActions(40, t));
  BatchedEnv b(c, 40, 5, 16);
  auto from = a.StateColumns();
  auto to = b.StateColumns();
  ASSERT_EQ(from.size(), to.size());
  for (size_t i = 0; i < to.size(); ++i) {
    ASSERT_EQ(to[i].name, from[i].name);
    ASSERT_EQ(to[i].bytes.size(), from[i].bytes.size());
    std::memcpy(to[i].bytes.data(), from[i].bytes.data(), from[i].bytes.size());
  }
  for (int t = 200; t < 400; ++t) {
    const auto acts = KernelRandomActions(40, t);
    a.Step(acts);
    b.Step(acts);
    ASSERT_TRUE(std::equal(a.obs().begin(), a.obs().end(), b.obs().begin())) << t;
  }
}

TEST(CellKernel, SixtyFiveThousandFourRoomsEnvsFitIn128MiB) {
  BatchedEnv env(TaskConfig(Task::kFourRooms), 65536, 1);
  EXPECT_LT(env.MemoryBytes(), size_t{128} << 20);
}

}  // namespace
}  // namespace gridppo::engine
