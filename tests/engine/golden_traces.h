// The golden trace files (reference data the tests trust) -> engine::ParseTraces. User trace files go through
// nn::ReadUserFile in the CLI instead; the engine only parses text.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "engine/trace.h"

namespace gridppo::engine {

inline std::vector<Trace> ReadGoldenTraces(const std::string& path) {
  std::ifstream in(path);
  if (!in) ADD_FAILURE() << "cannot open golden trace file " << path;
  return ParseTraces(in);
}

}  // namespace gridppo::engine
