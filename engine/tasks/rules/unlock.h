// Unlock's rules (envs/unlock.py: UnlockEnv.step): a toggle after which the door (TaskState.target) is open ends the
// episode rewarded.
#pragma once
#include "engine/tasks/rules/rules.h"

namespace gridppo::engine {

struct UnlockRules : PlainRules {
  static void AfterStep(const CellEnv& e, uint8_t action, const Before&, Transition& t) {
    if (action != kToggle) return;
    const uint8_t door = e.Cell(e.state->target_x, e.state->target_y);
    if (IsDoorCell(door) && DoorState(door) == kDoorOpen) {
      t.reward = e.GoalReward();
      t.terminated = true;
    }
  }
};

}  // namespace gridppo::engine
