// Line plots: Figure (panels of series, each an x/y polyline with an optional min-max band) -> cairo image
// surface (axes, nice ticks, labels, title, legend; text in DejaVu Sans through cairo's toy font API) -> PNG.
//
// Example:
//   gridppo::tools::Figure fig{"Learning curve", 2, {}};
//   gridppo::tools::Panel& p = fig.panels.emplace_back();
//   p.title = "return";  p.x_label = "timesteps";  p.y_label = "ep_rew_mean";
//   p.series.push_back({"seed 1", gridppo::tools::kPalette[0], xs, ys, {}, {}});
//   gridppo::tools::WriteFigurePng(fig, "curve.png");
//
// A NaN y (an empty CSV cell) breaks the line; a series with lo/hi fills the band between them under its line.
// Threading: any thread; calls share nothing.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace gridppo::tools {

struct PlotColor {
  double r, g, b;  // 0..1
};
// Distinguishable line colours (matplotlib's tab10 order), for series i use kPalette[i % kPaletteSize].
inline constexpr int kPaletteSize = 8;
extern const PlotColor kPalette[kPaletteSize];

struct Series {
  std::string label;  // legend text; empty: not in the legend
  PlotColor color;
  std::vector<double> x, y;
  std::vector<double> lo, hi;  // empty, or the band's bounds at each x
};

struct Panel {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::optional<std::pair<double, double>> y_range;  // fixed y limits (e.g. [0, 1] for a rate); else from the data
};

struct Figure {
  std::string title;
  int columns = 1;  // panels are laid out row by row in this many columns
  std::vector<Panel> panels;
  int panel_width = 900, panel_height = 280;  // pixels per panel, including its margins
};

// A plot could not be written (bad output path, cairo failure); the message names the file.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Pixel size of the PNG that WriteFigurePng writes for fig.
std::pair<int, int> FigureSize(const Figure& fig);
void WriteFigurePng(const Figure& fig, const std::string& png_path);

// About `target` round tick positions (1, 2 or 5 times a power of ten) covering [lo, hi].
std::vector<double> NiceTicks(double lo, double hi, int target);
// A tick label: 0, 0.25, 1.5, 20k, 1.2M, chosen from the tick spacing so that neighbours differ.
std::string TickLabel(double value, double spacing);

}  // namespace gridppo::tools
