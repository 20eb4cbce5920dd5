// Task layouts: blank and bordered grids, and the dispatch from a task's family to its generator
// (engine/tasks/layouts/generators.h).
#include "engine/task_layout.h"

#include <cassert>
#include <stdexcept>

#include "engine/tasks/layouts/generators.h"

namespace gridppo::engine {

TaskLayout BlankTaskLayout(int width, int height) {
  assert(width >= 3 && height >= 3 && width <= kMaxGridSide && height <= kMaxGridSide);
  TaskLayout l;
  l.width = width;
  l.height = height;
  l.stride = PlaneStride(width);
  return l;
}

TaskLayout BorderedTaskLayout(int width, int height) {
  TaskLayout l = BlankTaskLayout(width, height);
  for (int x = 0; x < width; ++x) {
    l.Set(x, 0, kCellWall);
    l.Set(x, height - 1, kCellWall);
  }
  for (int y = 0; y < height; ++y) {
    l.Set(0, y, kCellWall);
    l.Set(width - 1, y, kCellWall);
  }
  return l;
}

TaskLayout GenerateTaskLayout(Task task, uint64_t seed, uint64_t env_index, uint64_t episode_index) {
  const TaskSpec& spec = Spec(task);
  Draws d(seed, env_index, episode_index);
  switch (spec.family) {
    case Family::kEmpty: return GenerateEmpty(spec, d);
    case Family::kFourRooms: return GenerateFourRooms(spec, d);
    case Family::kDoorKey: return GenerateDoorKey(spec, d);
    case Family::kCrossing: return GenerateCrossing(spec, d);
    case Family::kLavaGap: return GenerateLavaGap(spec, d);
    case Family::kDistShift: return GenerateDistShift(spec, d);
    case Family::kDynamicObstacles: return GenerateDynamicObstacles(spec, d);
    case Family::kFetch: return GenerateFetch(spec, d);
    case Family::kGoToDoor: return GenerateGoToDoor(spec, d);
    case Family::kGoToObject: return GenerateGoToObject(spec, d);
    case Family::kPutNear: return GeneratePutNear(spec, d);
    case Family::kRedBlueDoors: return GenerateRedBlueDoors(spec, d);
    case Family::kMemory: return GenerateMemory(spec, d);
    case Family::kMultiRoom: return GenerateMultiRoom(spec, d);
    case Family::kLockedRoom: return GenerateLockedRoom(spec, d);
    case Family::kKeyCorridor: return GenerateKeyCorridor(spec, d);
    case Family::kUnlock: return GenerateUnlock(spec, d);
    case Family::kUnlockPickup: return GenerateUnlockPickup(spec, d);
    case Family::kBlockedUnlockPickup: return GenerateBlockedUnlockPickup(spec, d);
    case Family::kObstructedMaze: return GenerateObstructedMaze(spec, d);
    case Family::kPlayground: return GeneratePlayground(spec, d);
    case Family::kRobotToExit: break;
  }
  throw std::logic_error("RobotToExit has no cell layout");
}

}  // namespace gridppo::engine
