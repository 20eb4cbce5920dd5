// RedBlueDoors' rules (envs/redbluedoors.py: RedBlueDoorEnv.step): the doors' open states before and after the
// step decide. The blue door open after the step ends the episode, rewarded only if the red one was open before;
// the red door open after it while the blue one was open before ends it unrewarded. TaskState.target is the red
// door's cell, TaskState.other the blue one's (doors never move).
#pragma once
#include "engine/tasks/rules/rules.h"

namespace gridppo::engine {

struct RedBlueDoorsRules {
  static constexpr bool kTracksTarget = false;
  struct Before {
    bool red_open, blue_open;
  };
  static bool RedOpen(const CellEnv& e) { return IsOpen(e.Cell(e.state->target_x, e.state->target_y)); }
  static bool BlueOpen(const CellEnv& e) { return IsOpen(e.Cell(e.state->other_x, e.state->other_y)); }
  static bool IsOpen(uint8_t c) { return IsDoorCell(c) && DoorState(c) == kDoorOpen; }

  static uint8_t BeforeStep(const CellEnv& e, uint8_t action, Before& before) {
    before.red_open = RedOpen(e);
    before.blue_open = BlueOpen(e);
    return action;
  }
  static void AfterStep(const CellEnv& e, uint8_t, const Before& before, Transition& t) {
    if (BlueOpen(e)) {
      t.reward = before.red_open ? e.GoalReward() : 0.0;
      t.terminated = true;
    } else if (RedOpen(e) && before.blue_open) {
      t.reward = 0.0;
      t.terminated = true;
    }
  }
};

}  // namespace gridppo::engine
