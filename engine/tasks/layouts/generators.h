// The layout generator of every family: (its TaskSpec, one episode's Draws) -> TaskLayout, each the family's
// Minigrid _gen_grid rule for rule (see task_layout.h for what "the same distribution" means here). Each is defined
// in the family's own file of engine/tasks/; GenerateTaskLayout (task_layout.cc) picks one by the spec's family.
#pragma once
#include "engine/task.h"
#include "engine/task_layout.h"
#include "engine/tasks/layouts/draws.h"

namespace gridppo::engine {

TaskLayout GenerateEmpty(const TaskSpec& spec, Draws& d);             // empty.cc
TaskLayout GenerateFourRooms(const TaskSpec& spec, Draws& d);         // four_rooms.cc
TaskLayout GenerateDoorKey(const TaskSpec& spec, Draws& d);           // door_key.cc
TaskLayout GenerateCrossing(const TaskSpec& spec, Draws& d);          // crossing.cc
TaskLayout GenerateLavaGap(const TaskSpec& spec, Draws& d);           // lava_gap.cc
TaskLayout GenerateDistShift(const TaskSpec& spec, Draws& d);         // dist_shift.cc
TaskLayout GenerateDynamicObstacles(const TaskSpec& spec, Draws& d);  // dynamic_obstacles.cc
TaskLayout GenerateFetch(const TaskSpec& spec, Draws& d);             // fetch.cc
TaskLayout GenerateGoToDoor(const TaskSpec& spec, Draws& d);          // go_to_door.cc
TaskLayout GenerateGoToObject(const TaskSpec& spec, Draws& d);        // go_to_object.cc
TaskLayout GeneratePutNear(const TaskSpec& spec, Draws& d);           // put_near.cc
TaskLayout GenerateRedBlueDoors(const TaskSpec& spec, Draws& d);      // red_blue_doors.cc
TaskLayout GenerateMemory(const TaskSpec& spec, Draws& d);            // memory.cc
TaskLayout GenerateMultiRoom(const TaskSpec& spec, Draws& d);         // multi_room.cc
TaskLayout GenerateLockedRoom(const TaskSpec& spec, Draws& d);        // locked_room.cc
TaskLayout GenerateKeyCorridor(const TaskSpec& spec, Draws& d);       // key_corridor.cc
TaskLayout GenerateUnlock(const TaskSpec& spec, Draws& d);            // unlock.cc
TaskLayout GenerateUnlockPickup(const TaskSpec& spec, Draws& d);      // unlock_pickup.cc
TaskLayout GenerateBlockedUnlockPickup(const TaskSpec& spec, Draws& d);  // unlock_pickup.cc
TaskLayout GenerateObstructedMaze(const TaskSpec& spec, Draws& d);    // obstructed_maze.cc
TaskLayout GeneratePlayground(const TaskSpec& spec, Draws& d);        // playground.cc

}  // namespace gridppo::engine
