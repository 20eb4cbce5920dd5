// Test helper: reads the SB3/PyTorch reference JSON files from GRIDPPO_SHARED_DIR/reference (never copied here).
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace gridppo::ppo::refdata {

inline nlohmann::json LoadReference(const std::string& name) {
  const std::string path = std::string(GRIDPPO_SHARED_DIR) + "/reference/" + name;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open reference file " + path);
  return nlohmann::json::parse(in);
}

// JSON float32 values were written as their exact float64 widening, so the cast back is exact.
inline std::vector<float> Floats(const nlohmann::json& flat_or_nested) {
  std::vector<float> out;
  if (flat_or_nested.is_array()) {
    for (const auto& item : flat_or_nested) {
      const std::vector<float> sub = Floats(item);
      out.insert(out.end(), sub.begin(), sub.end());
    }
  } else {
    out.push_back(static_cast<float>(flat_or_nested.get<double>()));
  }
  return out;
}

inline std::vector<double> Doubles(const nlohmann::json& flat_or_nested) {
  std::vector<double> out;
  if (flat_or_nested.is_array()) {
    for (const auto& item : flat_or_nested) {
      const std::vector<double> sub = Doubles(item);
      out.insert(out.end(), sub.begin(), sub.end());
    }
  } else {
    out.push_back(flat_or_nested.get<double>());
  }
  return out;
}

}  // namespace gridppo::ppo::refdata
