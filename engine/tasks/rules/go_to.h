// GoToDoor's and GoToObject's rules (envs/gotodoor.py and envs/gotoobject.py: the same step): toggle ends the
// episode (what it toggled still changes: a door opens, a box vanishes); done ends it too, rewarded when the agent
// stands 4-adjacent to target_pos (TaskState.target: the target's cell at reset, even after it was carried off;
// which way the agent faces is not checked).
#pragma once
#include <cstdlib>

#include "engine/tasks/rules/rules.h"

namespace gridppo::engine {

struct GoToRules : PlainRules {
  static void AfterStep(const CellEnv& e, uint8_t action, const Before&, Transition& t) {
    if (action == kToggle) t.terminated = true;
    if (action == kDone) {
      const int dx = std::abs(*e.x - e.state->target_x), dy = std::abs(*e.y - e.state->target_y);
      if (dx + dy == 1) t.reward = e.GoalReward();
      t.terminated = true;
    }
  }
};

}  // namespace gridppo::engine
