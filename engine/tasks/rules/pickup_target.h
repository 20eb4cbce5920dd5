// The rules of the families whose goal is to pick one object up (envs/keycorridor.py, unlockpickup.py,
// blockedunlockpickup.py, obstructedmaze.py and obstructedmaze_v1.py): a pickup action while the target is in the
// agent's hands ends the episode rewarded. The target is an identity, not a look (`self.carrying == self.obj`), so
// MiniGridStep tracks it in TaskState.target: a look-alike picked up is not the target, and a target box toggled
// away is gone for good.
#pragma once
#include "engine/tasks/rules/rules.h"

namespace gridppo::engine {

struct PickupTargetRules : PlainRules {
  static constexpr bool kTracksTarget = true;
  static void AfterStep(const CellEnv& e, uint8_t action, const Before&, Transition& t) {
    if (action == kPickup && e.state->target_x == kTargetCarried) {
      t.reward = e.GoalReward();
      t.terminated = true;
    }
  }
};

}  // namespace gridppo::engine
