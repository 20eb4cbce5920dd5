// PutNear's rules (envs/putnear.py: PutNearEnv.step): picking up anything but the object to move ends the episode
// (TaskState.mission [move type, move colour, target type, target colour]); a drop while carrying ends it too,
// rewarded when the object landed on a cell 8-adjacent to (or on the row or column next to) target_pos
// (TaskState.target). A drop into a full cell fails and still ends the episode, unrewarded.
#pragma once
#include <cstdlib>

#include "engine/tasks/rules/rules.h"

namespace gridppo::engine {

struct PutNearRules {
  static constexpr bool kTracksTarget = false;
  struct Before {
    uint8_t carried;
  };
  static uint8_t BeforeStep(const CellEnv& e, uint8_t action, Before& before) {
    before.carried = *e.carrying;
    return action;
  }
  static void AfterStep(const CellEnv& e, uint8_t action, const Before& before, Transition& t) {
    if (action == kPickup && *e.carrying != kCellEmpty &&
        !LooksLike(*e.carrying, e.state->mission[0], e.state->mission[1])) {
      t.terminated = true;
    }
    if (action == kDrop && before.carried != kCellEmpty) {
      // `grid.get(front) is preCarrying`: the drop went through exactly when the hands are empty now.
      const int ox = e.FrontX(), oy = e.FrontY();
      if (*e.carrying == kCellEmpty && std::abs(ox - e.state->target_x) <= 1 && std::abs(oy - e.state->target_y) <= 1) {
        t.reward = e.GoalReward();
      }
      t.terminated = true;
    }
  }
};

}  // namespace gridppo::engine
