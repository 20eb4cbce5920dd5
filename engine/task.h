// Task registry: a task id (Minigrid's registered name, or the study's RobotToExit) -> TaskSpec, the settings that
// Minigrid's env constructor fixes (family, grid size, step limit, occlusion, the family's own parameters).
// EnvConfig names a Task; GridBatch resolves it; the family picks the layout generator and the step's rules
// (engine/tasks/).
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace gridppo::engine {

// A task is an index into kTaskSpecs. RobotToExit is first so that a zero-initialised config, and every existing
// config file, keeps the study's task; the five tasks of the first suite keep their values. The other ids have no
// enumerator: they are reached by name (TaskFromName) or index.
enum class Task : uint8_t { kRobotToExit, kEmpty8, kFourRooms, kSimpleCrossingS9N1, kLavaGapS7, kDoorKey8 };

// One Minigrid env class (or a group that shares its _gen_grid and step), as engine/tasks/ lays them out.
enum class Family : uint8_t {
  kRobotToExit,
  kEmpty,             // envs/empty.py
  kFourRooms,         // envs/fourrooms.py
  kDoorKey,           // envs/doorkey.py
  kCrossing,          // envs/crossing.py: LavaCrossing and SimpleCrossing
  kLavaGap,           // envs/lavagap.py
  kDistShift,         // envs/distshift.py
  kDynamicObstacles,  // envs/dynamicobstacles.py
  kFetch,             // envs/fetch.py
  kGoToDoor,          // envs/gotodoor.py
  kGoToObject,        // envs/gotoobject.py
  kPutNear,           // envs/putnear.py
  kRedBlueDoors,      // envs/redbluedoors.py
  kMemory,            // envs/memory.py
  kMultiRoom,         // envs/multiroom.py
  kLockedRoom,        // envs/lockedroom.py
  kKeyCorridor,       // envs/keycorridor.py (a RoomGrid)
  kUnlock,            // envs/unlock.py (a RoomGrid)
  kUnlockPickup,      // envs/unlockpickup.py (a RoomGrid)
  kBlockedUnlockPickup,  // envs/blockedunlockpickup.py (a RoomGrid)
  kObstructedMaze,    // envs/obstructedmaze.py and obstructedmaze_v1.py (RoomGrids)
  kPlayground,        // envs/playground.py
};
inline constexpr int kNumFamilies = static_cast<int>(Family::kPlayground) + 1;

// The constructor arguments a registration passes, by the names the family's Python class gives them. Each family
// reads only its own; the rest stay 0 / false.
struct TaskParams {
  int size = 0;                 // Empty, DoorKey, Crossing, LavaGap, DynamicObstacles, Fetch, GoTo*, PutNear,
                                // RedBlueDoors, Memory: the constructor's size
  int count = 0;                // n_obstacles, numObjs, num_crossings
  bool random_start = false;    // Empty, DynamicObstacles: agent_start_pos=None; Memory: random_length
  bool lava = false;            // Crossing: obstacle_type Lava (else Wall)
  int strip2_row = 0;           // DistShift
  int room_size = 0;            // RoomGrid families (KeyCorridor, Unlock*, ObstructedMaze)
  int num_rows = 0, num_cols = 0;
  int min_rooms = 0, max_rooms = 0, max_room_size = 0;  // MultiRoom
  // ObstructedMaze: 1Dl* (num_quarters 0) or Full (num_quarters 1, 2 or 4), agent_room, key_in_box, blocked, and
  // the obstructedmaze_v1.py version (keys placed after every door and ball).
  int num_quarters = 0;
  int agent_room_x = 0, agent_room_y = 0;
  bool key_in_box = false, blocked = false, v1 = false;
};

struct TaskSpec {
  std::string_view name;   // the registered gymnasium id
  Family family;
  int width, height;       // grid, border included (0: RobotToExit's env.size)
  int max_steps;           // Minigrid's default (0: RobotToExit's 4 * size^2 rule)
  bool see_through_walls;  // Minigrid's constructor value
  TaskParams params;
};

inline constexpr int kNumTasks = 76;
extern const std::array<TaskSpec, kNumTasks> kTaskSpecs;

// The largest grid of any task (MultiRoom's 25x25): planes, positions and BFS states are sized from it.
inline constexpr int kMaxGridSide = 25;
inline constexpr int kMaxGridCells = kMaxGridSide * kMaxGridSide;

inline const TaskSpec& Spec(Task t) { return kTaskSpecs[static_cast<int>(t)]; }
inline std::string_view TaskName(Task t) { return Spec(t).name; }
inline Family FamilyOf(Task t) { return Spec(t).family; }
// nullopt for an unknown name.
std::optional<Task> TaskFromName(std::string_view name);
// The family's name as engine/tasks/ names it ("DoorKey", "ObstructedMaze", ...).
std::string_view FamilyName(Family f);
// The object types (Minigrid's OBJECT_TO_IDX, bit t) a task's grids hold beyond empty cells and walls: goal, lava,
// door, key, ball, box.
uint32_t TaskObjectTypes(Task task);

// The size of the task's action space: Minigrid's Discrete(7), but Dynamic-Obstacles' Discrete(3) (left, right,
// forward; its step maps the others to left, so an env still takes all 7). A policy acts over this many.
inline int TaskActionCount(Task t) { return FamilyOf(t) == Family::kDynamicObstacles ? 3 : 7; }

// Whether the family's episodes carry a TaskState (a mission with parameters, a target, obstacles): every family
// but those whose step is MiniGridEnv.step's and whose mission is one fixed string.
constexpr bool FamilyKeepsState(Family f) {
  switch (f) {
    case Family::kRobotToExit:
    case Family::kEmpty:
    case Family::kFourRooms:
    case Family::kDoorKey:
    case Family::kCrossing:
    case Family::kLavaGap:
    case Family::kDistShift:
    case Family::kMultiRoom:
    case Family::kPlayground: return false;
    default: return true;
  }
}

}  // namespace gridppo::engine
