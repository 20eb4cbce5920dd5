// A family -> its step's Rules type (engine/tasks/rules/rules.h), and one env's whole task step under those Rules: the
// hooks around MiniGridStep, without the kernel's step count, limit and episode sums. The cell kernel steps every env
// through RulesStep, and ShortestPath searches with the same call, so the planner's rules are the step's own.
// Header-only and stateless: any thread, on its own env.
#pragma once
#include <cstdint>

#include "engine/step.h"
#include "engine/task.h"
#include "engine/tasks/rules/dynamic_obstacles.h"
#include "engine/tasks/rules/fetch.h"
#include "engine/tasks/rules/go_to.h"
#include "engine/tasks/rules/memory.h"
#include "engine/tasks/rules/pickup_target.h"
#include "engine/tasks/rules/put_near.h"
#include "engine/tasks/rules/red_blue_doors.h"
#include "engine/tasks/rules/rules.h"
#include "engine/tasks/rules/unlock.h"

namespace gridppo::engine {

// The task's env.step for one env after its step count was set in e.step: BeforeStep, MiniGridStep, AfterStep.
template <class Rules>
[[gnu::always_inline]] inline Transition RulesStep(const CellEnv& e, uint8_t action) {
  typename Rules::Before before{};
  const uint8_t a = Rules::BeforeStep(e, action, before);
  Transition t = MiniGridStep<Rules::kTracksTarget>(e, a);
  Rules::AfterStep(e, a, before, t);
  return t;
}

// Calls fn(Rules{}) with the Rules type of the family's step (PlainRules where the env class keeps
// MiniGridEnv.step).
template <typename Fn>
void DispatchRules(Family family, Fn&& fn) {
  switch (family) {
    case Family::kDynamicObstacles: fn(DynamicObstaclesRules{}); break;
    case Family::kFetch: fn(FetchRules{}); break;
    case Family::kGoToDoor:
    case Family::kGoToObject: fn(GoToRules{}); break;
    case Family::kPutNear: fn(PutNearRules{}); break;
    case Family::kRedBlueDoors: fn(RedBlueDoorsRules{}); break;
    case Family::kMemory: fn(MemoryRules{}); break;
    case Family::kUnlock: fn(UnlockRules{}); break;
    case Family::kKeyCorridor:
    case Family::kUnlockPickup:
    case Family::kBlockedUnlockPickup:
    case Family::kObstructedMaze: fn(PickupTargetRules{}); break;
    default: fn(PlainRules{}); break;
  }
}

}  // namespace gridppo::engine
