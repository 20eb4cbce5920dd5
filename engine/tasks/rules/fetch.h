// Fetch's rules (envs/fetch.py: FetchEnv.step): once the agent holds anything the episode ends, rewarded when the
// object's type and colour are the mission's (TaskState.mission [type, colour, ...]; look, not identity: a
// duplicate of the target counts).
#pragma once
#include "engine/tasks/rules/rules.h"

namespace gridppo::engine {

struct FetchRules : PlainRules {
  static void AfterStep(const CellEnv& e, uint8_t, const Before&, Transition& t) {
    if (*e.carrying == kCellEmpty) return;
    t.reward = LooksLike(*e.carrying, e.state->mission[0], e.state->mission[1]) ? e.GoalReward() : 0.0;
    t.terminated = true;
  }
};

}  // namespace gridppo::engine
