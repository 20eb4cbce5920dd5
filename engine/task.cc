// Task names -> Task, for traces and the command line.
#include "engine/task.h"

namespace gridppo::engine {

std::optional<Task> TaskFromName(std::string_view name) {
  for (int i = 0; i < kNumTasks; ++i) {
    if (kTaskSpecs[i].name == name) return static_cast<Task>(i);
  }
  return std::nullopt;
}

}  // namespace gridppo::engine
