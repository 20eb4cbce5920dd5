// The 7 Minigrid actions as the policy emits them (uint8 per env) and the step kernel consumes them.
#pragma once
#include <cstdint>

namespace gridppo::engine {

// Minigrid's Actions enum. In RobotToExit only the first three change the state; 3..6 still count as a step.
enum Action : uint8_t { kLeft = 0, kRight = 1, kForward = 2, kPickup = 3, kDrop = 4, kToggle = 5, kDone = 6 };
inline constexpr int kNumActions = 7;

}  // namespace gridppo::engine
