// GRIDPPO_CHECK stays on in every build type (Release included: this suite runs there), names what broke and aborts;
// the trajectory buffer's ownership protocol is guarded by it.
#include "engine/check.h"

#include <gtest/gtest.h>

#include "engine/trajectory_buffer.h"

namespace gridppo::engine {
namespace {

TEST(CheckDeathTest, FailingCheckAbortsNamingTheInvariant) {
  const int slots = 2;
  EXPECT_DEATH(GRIDPPO_CHECK(slots > 2, "too few slots"), "internal check failed: too few slots \\(slots > 2\\)");
  GRIDPPO_CHECK(slots == 2, "never printed");
}

TEST(CheckDeathTest, ReleasingASlabTheLearnerDoesNotHoldAbortsInRelease) {
  EXPECT_DEATH(
      {
        TrajectoryBuffer buffer(SlabShape{.n_steps = 2, .n_envs = 2, .obs_size = 1, .n_blocks = 1}, 2);
        buffer.Release(0);
      },
      "Release of a slab the learner does not hold");
}

}  // namespace
}  // namespace gridppo::engine
