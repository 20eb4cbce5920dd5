// The step's rules: one env's state (CellEnv) and an action -> Rules::BeforeStep -> MiniGridStep (Minigrid's
// MiniGridEnv.step, every object's rule) -> Rules::AfterStep -> the Transition. A family whose env class overrides
// step() brings a Rules type in its own header of engine/tasks/ (the hooks run where its Python step runs code
// before and after super().step()); the others use PlainRules. The cell kernel instantiates its step loop once per
// Rules type, so the hooks inline and a family pays only for its own rules.
//
// A Rules type has:
//   kTracksTarget  whether MiniGridStep keeps TaskState's target through pickup, drop and toggle (an object
//                  identity: Minigrid compares `self.carrying == self.obj` by identity, not by look);
//   Before         what BeforeStep saw, for AfterStep;
//   BeforeStep(env, action, before) -> the action MiniGridStep takes;
//   AfterStep(env, action, before, transition) overrides reward and terminated (never truncated).
// Header-only and stateless: any thread, on its own env.
#pragma once
#include <array>
#include <cstdint>

#include "engine/actions.h"
#include "engine/cell.h"
#include "engine/direction.h"
#include "engine/transition.h"
#include "engine/task_state.h"

namespace gridppo::engine {

// One env as the step sees it: pointers into GridBatch's columns and the values of its step.
struct CellEnv {
  uint8_t* plane;
  int stride, width, height;
  uint8_t *x, *y, *dir, *carrying;
  TaskState* state;          // nullptr for a family that keeps none
  int step;                  // step_count after this step's increment
  double max_steps;          // as a double: the reward divides by it
  int num_obstacles;         // the family's count (Dynamic-Obstacles)
  uint64_t seed, env_index, episode;  // Dynamic-Obstacles' in-step draws
  // A replay's recorded obstacle positions after this step (FORMAT_SUITE's "obstacles"), in place of the draws.
  const std::array<std::array<uint8_t, 2>, kMaxObstacles>* forced_obstacles = nullptr;

  uint8_t& Cell(int cx, int cy) const { return plane[cy * stride + cx]; }
  bool Inside(int cx, int cy) const {
    return (static_cast<unsigned>(cx) < static_cast<unsigned>(width)) &
           (static_cast<unsigned>(cy) < static_cast<unsigned>(height));
  }
  int FrontX() const { return *x + kDirDx[*dir]; }
  int FrontY() const { return *y + kDirDy[*dir]; }
  // MiniGridEnv._reward: 1 - 0.9 * (step_count / max_steps), in double, in that order (no fused multiply-add: the
  // files that include this are compiled with -ffp-contract=off).
  double GoalReward() const { return 1.0 - 0.9 * (static_cast<double>(step) / max_steps); }
};

// MiniGridEnv.step after step_count += 1, without its truncation test (the kernel's). The front cell lies inside
// the grid for every layout a task makes (the agent stands inside walls); a state that puts it outside (set_state
// can) reads a wall there, which no action changes.
template <bool kTracksTarget>
[[gnu::always_inline]] inline Transition MiniGridStep(const CellEnv& e, uint8_t action) {
  // The pose and the hands in locals, stored back once: the plane's byte stores may alias anything a CellEnv points
  // at, so reading them through the pointers after a store would reload them.
  const int dir = *e.dir, x = *e.x, y = *e.y;
  uint8_t carrying = *e.carrying;
  int new_dir = dir, nx = x, ny = y;
  const int fx = x + kDirDx[dir], fy = y + kDirDy[dir];
  uint8_t outside = kCellWall;
  uint8_t& front = e.Inside(fx, fy) ? e.Cell(fx, fy) : outside;
  const uint8_t fc = front;
  Transition t{0.0, false, false};
  switch (action) {
    case kLeft: new_dir = (dir + 3) & 3; break;
    case kRight: new_dir = (dir + 1) & 3; break;
    case kForward:
      if (kCellTable[fc].overlap) nx = fx, ny = fy;
      if (fc == kCellGoal) {
        t.terminated = true;
        t.reward = e.GoalReward();
      }
      t.terminated |= fc == kCellLava;  // lava ends the episode with reward 0, the agent on the lava
      break;
    case kPickup:  // a key, ball or box, and only with empty hands
      if (kCellTable[fc].pickup && carrying == kCellEmpty) {
        carrying = fc;
        front = kCellEmpty;
        if constexpr (kTracksTarget) {
          if (e.state->target_x == fx && e.state->target_y == fy) e.state->target_x = kTargetCarried;
        }
      }
      break;
    case kDrop:  // only onto an empty cell
      if (fc == kCellEmpty && carrying != kCellEmpty) {
        front = carrying;
        carrying = kCellEmpty;
        if constexpr (kTracksTarget) {
          if (e.state->target_x == kTargetCarried) {
            e.state->target_x = static_cast<uint8_t>(fx);
            e.state->target_y = static_cast<uint8_t>(fy);
          }
        }
      }
      break;
    case kToggle:
      if (IsDoorCell(fc)) {
        const int color = CellColor(fc), state = DoorState(fc);
        if (state == kDoorLocked) {
          // Door.toggle: a key of the door's colour unlocks and opens in one toggle, and stays in hand.
          if (IsKeyCell(carrying) && CellColor(carrying) == color) front = DoorCell(color, kDoorOpen);
        } else {
          front = DoorCell(color, state == kDoorOpen ? kDoorClosed : kDoorOpen);
        }
      } else if (IsBoxCell(fc)) {
        // Box.toggle: the box is replaced by its content, or vanishes. Either way the box object is gone.
        front = BoxContent(fc);
        if constexpr (kTracksTarget) {
          if (e.state->target_x == fx && e.state->target_y == fy) e.state->target_x = kTargetGone;
        }
      }
      break;
    default: break;  // done: a step that changes nothing
  }
  *e.dir = static_cast<uint8_t>(new_dir);
  *e.x = static_cast<uint8_t>(nx);
  *e.y = static_cast<uint8_t>(ny);
  *e.carrying = carrying;
  return t;
}

// The families whose env class keeps MiniGridEnv.step as it is.
struct PlainRules {
  static constexpr bool kTracksTarget = false;
  struct Before {};
  static uint8_t BeforeStep(const CellEnv&, uint8_t action, Before&) { return action; }
  static void AfterStep(const CellEnv&, uint8_t, const Before&, Transition&) {}
};

// The object type and colour a code shows (WorldObj.encode's first two numbers).
inline bool LooksLike(uint8_t code, uint8_t type, uint8_t color) {
  return kCellTable[code].triple[0] == type && kCellTable[code].triple[1] == color;
}

}  // namespace gridppo::engine
