// ShortestPath: Layout -> BFS over (x, y, dir) -> minimal number of left/right/forward actions from the start
// (1,1) facing right to entering the goal (size-2, size-2), or nullopt when the goal is unreachable.
#pragma once
#include <optional>

#include "engine/layout.h"

namespace gridppo::engine {

std::optional<int> ShortestPath(const Layout& layout);

}  // namespace gridppo::engine
