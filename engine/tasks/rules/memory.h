// Memory's rules (envs/memory.py: MemoryEnv.step): pickup is turned into toggle before the step (so nothing can be
// carried); after any action, standing on success_pos (TaskState.target) ends the episode rewarded, on failure_pos
// (TaskState.other) unrewarded.
#pragma once
#include "engine/tasks/rules/rules.h"

namespace gridppo::engine {

struct MemoryRules : PlainRules {
  static uint8_t BeforeStep(const CellEnv&, uint8_t action, Before&) {
    return action == kPickup ? static_cast<uint8_t>(kToggle) : action;
  }
  static void AfterStep(const CellEnv& e, uint8_t, const Before&, Transition& t) {
    if (*e.x == e.state->target_x && *e.y == e.state->target_y) {
      t.reward = e.GoalReward();
      t.terminated = true;
    }
    if (*e.x == e.state->other_x && *e.y == e.state->other_y) {
      t.reward = 0.0;
      t.terminated = true;
    }
  }
};

}  // namespace gridppo::engine
