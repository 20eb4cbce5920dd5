// Learning curves: progress.csv (SB3 keys, one row per update) -> columns by name -> plot panels -> PNG.
//
//   learning_curve.png (one per run directory): rollout/ep_rew_mean, rollout/success_rate and rollout/ep_len_mean
//   over time/total_timesteps, stacked, sharing the x axis.
//
// Threading: any thread; calls share nothing.
#pragma once

#include <string>
#include <vector>

namespace gridppo::tools {

// The named columns of a progress.csv, as doubles; an empty cell is NaN (SB3 leaves a key not logged in an update
// empty, e.g. ep_rew_mean before the first episode ends). Throws std::runtime_error naming the file when it cannot
// be read, has no header or lacks one of the columns.
std::vector<std::vector<double>> ReadProgressColumns(const std::string& progress_csv,
                                                     const std::vector<std::string>& columns);

// Draws the run's learning curve from its progress.csv into png_path (1000 x 944 px). Throws std::runtime_error
// (PlotError for the output) naming the file on failure.
void WriteLearningCurve(const std::string& progress_csv, const std::string& png_path);

}  // namespace gridppo::tools
