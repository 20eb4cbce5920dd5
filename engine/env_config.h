// Env parameters: plain data, validated once by Validate(), then read by the layout generator and the step kernels.
#pragma once
#include <stdexcept>
#include <string>

namespace gridppo::engine {

// A bad env parameter; the message names the field (`env.<field>`) and the bad value.
class EnvConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The study's RobotToExit task: a square grid with a wall ring, start (1,1) facing right, goal (size-2, size-2).
struct EnvConfig {
  static constexpr int kMinSize = 5;
  static constexpr int kMaxSize = 16;
  static constexpr int kMinViewSize = 3;
  static constexpr int kMaxViewSize = 11;

  int size = 10;                 // grid side including the border walls, in [5, 16]
  double wall_prob = 0.025;      // probability that an inner cell (not start or goal) is a wall, in [0, 1]
  int max_steps = 0;             // episode step limit; 0 means 4 * size * size
  int view_size = 7;             // side of the egocentric view, odd, in [3, 11]
  bool see_through_walls = true; // false: Minigrid's Grid.process_vis occlusion
  bool ensure_solvable = false;  // redraw layouts whose goal cannot be reached (next redraw index of the same draw)

  int MaxSteps() const { return max_steps == 0 ? 4 * size * size : max_steps; }
  int ObsSize() const { return view_size * view_size * 3; }
  int GoalX() const { return size - 2; }
  int GoalY() const { return size - 2; }
  // Throws EnvConfigError, e.g. "env.wall_prob must be in [0, 1] (got 1.5)".
  void Validate() const;
};

}  // namespace gridppo::engine
