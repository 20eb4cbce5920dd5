// GRIDPPO_CHECK stays on in every build type (Release included: this suite runs there), names what broke and aborts;
// the slot ring's ownership protocol is guarded by it.
#include "engine/check.h"

#include <gtest/gtest.h>

#include "engine/slot_ring.h"

namespace gridppo::engine {
namespace {

TEST(CheckDeathTest, FailingCheckAbortsNamingTheInvariant) {
  const int slots = 2;
  EXPECT_DEATH(GRIDPPO_CHECK(slots > 2, "too few slots"), "internal check failed: too few slots \\(slots > 2\\)");
  GRIDPPO_CHECK(slots == 2, "never printed");
}

TEST(CheckDeathTest, ReleasingASlotTheReaderDoesNotHoldAbortsInRelease) {
  EXPECT_DEATH(
      {
        SlotRingProtocol ring(2, 1);
        ring.Release(0);
      },
      "Release of a slot the reader does not hold");
}

}  // namespace
}  // namespace gridppo::engine
