// A config trained to its end on a given thread count -> the run-state bytes of its final checkpoint (every byte but
// the wall-clock times), for the tests that compare runs bit for bit (thread counts, sync vs async, seeds).
#pragma once

#include <tbb/global_control.h>

#include <filesystem>
#include <string>

#include "ppo/checkpoint.h"
#include "ppo/config.h"
#include "ppo/learner.h"
#include "temp_path.h"

namespace gridppo::ppo {

inline std::string TrainAndCheckpoint(const Config& cfg, int threads, const std::string& name) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  Learner learner(cfg);
  while (!learner.Done()) learner.RunUpdate();
  const std::string path = test::TempPath(name);
  SaveCheckpoint(path, learner);
  std::string bytes = RunStateBytes(path);
  std::filesystem::remove(path);
  return bytes;
}

}  // namespace gridppo::ppo
