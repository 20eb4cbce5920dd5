// progress.csv -> header lookup -> per-row cells (quoted cells are not produced by the logger) -> three panels.
#include "tools/learning_curve.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "nn/user_file.h"
#include "ppo/progress_csv.h"
#include "tools/plot.h"

namespace gridppo::tools {
namespace {

// A line without the '\r' a CRLF file leaves at its end.
std::string_view Chomped(const std::string& line) {
  std::string_view v(line);
  if (!v.empty() && v.back() == '\r') v.remove_suffix(1);
  return v;
}

double ParseCell(std::string_view view) {
  if (view.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::string cell(view);
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() ? std::numeric_limits<double>::quiet_NaN() : v;
}

}  // namespace

std::vector<std::vector<double>> ReadProgressColumns(const std::string& progress_csv,
                                                     const std::vector<std::string>& columns) {
  // Through the user-file helper: a FIFO or /dev/zero under the name is refused, not read for ever.
  std::istringstream in(nn::ReadUserFile(progress_csv, nn::kMaxRunLogBytes, "progress file"));
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(fmt::format("progress file '{}' has no header", progress_csv));
  const std::vector<std::string_view> header = ppo::SplitCsvCells(Chomped(line));
  std::vector<size_t> index;
  for (const std::string& name : columns) {
    size_t k = 0;
    while (k < header.size() && header[k] != name) ++k;
    if (k == header.size()) {
      throw std::runtime_error(fmt::format("progress file '{}' has no column '{}'", progress_csv, name));
    }
    index.push_back(k);
  }
  std::vector<std::vector<double>> out(columns.size());
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string_view> cells = ppo::SplitCsvCells(Chomped(line));
    for (size_t c = 0; c < columns.size(); ++c) {
      out[c].push_back(index[c] < cells.size() ? ParseCell(cells[index[c]]) : std::numeric_limits<double>::quiet_NaN());
    }
  }
  return out;
}

void WriteLearningCurve(const std::string& progress_csv, const std::string& png_path) {
  const auto cols = ReadProgressColumns(
      progress_csv, {"time/total_timesteps", "rollout/ep_rew_mean", "rollout/success_rate", "rollout/ep_len_mean"});
  const std::string run = std::filesystem::absolute(progress_csv).parent_path().filename().string();
  Figure fig;
  fig.title = fmt::format("Learning curve: {} ({} updates)", run, cols[0].size());
  fig.panel_width = 1000;
  fig.panel_height = 300;
  struct Spec {
    const char* title;
    const char* y_label;
    const char* legend;
    int column, color;
  };
  const Spec specs[] = {
      {"Return", "ep_rew_mean", "rollout/ep_rew_mean (last 100 episodes)", 1, 0},
      {"Success", "success rate", "rollout/success_rate (last 100 episodes)", 2, 2},
      {"Episode length", "ep_len_mean (steps)", "rollout/ep_len_mean (last 100 episodes)", 3, 1},
  };
  for (const Spec& s : specs) {
    Panel& p = fig.panels.emplace_back();
    p.title = s.title;
    p.x_label = "timesteps";
    p.y_label = s.y_label;
    p.series.push_back({s.legend, kPalette[s.color], cols[0], cols[s.column], {}, {}});
    if (s.column == 2) p.y_range = std::make_pair(0.0, 1.0);
  }
  WriteFigurePng(fig, png_path);
}

}  // namespace gridppo::tools
