// ShortestPath: Layout -> BFS over (x, y, dir) -> minimal number of left/right/forward actions from the start
// (1,1) facing right to entering the goal (size-2, size-2), or nullopt when the goal is unreachable.
// TaskLayout -> BFS over (x, y, dir, door state, key position or carried) -> minimal number of actions from the
// layout's agent start to a forward step onto a goal; pickup, drop and toggle count like moves, lava ends a path.
#pragma once
#include <optional>

#include "engine/layout.h"
#include "engine/task_layout.h"

namespace gridppo::engine {

std::optional<int> ShortestPath(const Layout& layout);
// At most one door and one key take part in the state (every registered task has at most one of each); a second
// door or key is treated as fixed scenery (walls for a closed door), which can only lengthen the path.
std::optional<int> ShortestPath(const TaskLayout& layout);

}  // namespace gridppo::engine
