// Task registry: a task id (Minigrid's registered name, or the study's RobotToExit) -> TaskSpec, the settings that
// Minigrid's env constructor fixes (grid side, step limit, occlusion). EnvConfig names a Task; GridBatch resolves it.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace gridppo::engine {

// RobotToExit is first so that a zero-initialised config, and every existing config file, keeps the study's task.
enum class Task : uint8_t { kRobotToExit, kEmpty8, kFourRooms, kSimpleCrossingS9N1, kLavaGapS7, kDoorKey8 };
inline constexpr int kNumTasks = 6;

struct TaskSpec {
  std::string_view name;   // the registered gymnasium id
  int size;                // grid side, border included (0: RobotToExit's env.size)
  int max_steps;           // Minigrid's default (0: RobotToExit's 4 * size^2 rule)
  bool see_through_walls;  // Minigrid's constructor value
};

inline constexpr std::array<TaskSpec, kNumTasks> kTaskSpecs = {{
    {"RobotToExit", 0, 0, true},
    {"MiniGrid-Empty-8x8-v0", 8, 4 * 8 * 8, true},
    {"MiniGrid-FourRooms-v0", 19, 100, false},
    {"MiniGrid-SimpleCrossingS9N1-v0", 9, 4 * 9 * 9, false},
    {"MiniGrid-LavaGapS7-v0", 7, 4 * 7 * 7, false},
    {"MiniGrid-DoorKey-8x8-v0", 8, 10 * 8 * 8, false},
}};

// The largest grid of any Minigrid task: the cell plane's side.
inline constexpr int kPlaneSide = 19;
inline constexpr int kPlaneCells = kPlaneSide * kPlaneSide;

inline const TaskSpec& Spec(Task t) { return kTaskSpecs[static_cast<int>(t)]; }
inline std::string_view TaskName(Task t) { return Spec(t).name; }
// nullopt for an unknown name.
std::optional<Task> TaskFromName(std::string_view name);

}  // namespace gridppo::engine
