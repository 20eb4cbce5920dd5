// Figure -> per panel: data limits -> nice ticks -> grid and ticks, frame, labels -> bands, then lines (clipped)
// -> legend in the emptiest corner -> cairo_surface_write_to_png_stream -> nn::WriteFileAtomically.
#include "tools/plot.h"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <functional>
#include <memory>
#include <numbers>
#include <string>

#include "nn/atomic_file.h"

namespace gridppo::tools {

const PlotColor kPalette[kPaletteSize] = {
    {0.122, 0.467, 0.706}, {1.000, 0.498, 0.055}, {0.173, 0.627, 0.173}, {0.839, 0.153, 0.157},
    {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294}, {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498},
};

namespace {

constexpr int kTitleHeight = 44;  // figure title strip, when there is a title
constexpr double kLeft = 82, kRight = 24, kTop = 36, kBottom = 54;  // panel margins around the plot area
constexpr const char* kFont = "DejaVu Sans";

struct Limits {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  // Empty or degenerate data still gets a drawable axis.
  void Settle() {
    if (!(lo <= hi)) lo = 0, hi = 1;
    if (lo == hi) {
      const double pad = lo == 0 ? 1 : 0.5 * std::abs(lo);
      lo -= pad, hi += pad;
    }
  }
};

// Maps data to pixels inside one panel's plot area.
struct Axes {
  double x0, y0, w, h;  // plot area in pixels (y0 is its top)
  double xlo, xhi, ylo, yhi;
  double X(double x) const { return x0 + (x - xlo) / (xhi - xlo) * w; }
  double Y(double y) const { return y0 + h - (y - ylo) / (yhi - ylo) * h; }
};

void Text(cairo_t* cr, const std::string& s, double x, double y, double size, double align_x, double align_y,
          bool bold = false) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  // align 0 = left/top, 0.5 = centre, 1 = right/bottom; y alignment uses the cap height (about 0.72 em), not the
  // glyphs' own extents, so that labels of one row share a baseline.
  cairo_move_to(cr, x - e.x_advance * align_x, y + 0.72 * size * (1 - align_y));
  cairo_show_text(cr, s.c_str());
}

double TextWidth(cairo_t* cr, const std::string& s, double size) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return e.x_advance;
}

// Runs of consecutive points where every given coordinate is finite.
template <typename Fn>
void ForEachRun(size_t n, const std::function<bool(size_t)>& ok, Fn&& run) {
  size_t i = 0;
  while (i < n) {
    while (i < n && !ok(i)) ++i;
    size_t j = i;
    while (j < n && ok(j)) ++j;
    if (j > i) run(i, j);
    i = j;
  }
}

// A panel's plot area in pixels and its ticks.
struct Frame {
  Axes ax;
  std::vector<double> xt, yt;  // tick positions
  double xs = 1, ys = 1;       // tick spacings (1 with a single tick), for labels and the in-range test
};

// The data range (a fixed y range replaces the data's), widened to whole ticks unless the y range is fixed.
Frame LayOutFrame(const Panel& panel, double px, double py, double pw, double ph) {
  Limits xl, yl;
  for (const Series& s : panel.series) {
    for (double v : s.x) xl.Add(v);
    for (double v : s.y) yl.Add(v);
    for (double v : s.lo) yl.Add(v);
    for (double v : s.hi) yl.Add(v);
  }
  if (panel.y_range) yl.lo = panel.y_range->first, yl.hi = panel.y_range->second;
  xl.Settle();
  yl.Settle();
  Frame f{.ax = {px + kLeft, py + kTop, pw - kLeft - kRight, ph - kTop - kBottom, xl.lo, xl.hi, yl.lo, yl.hi},
          .xt = NiceTicks(xl.lo, xl.hi, 6),
          .yt = NiceTicks(yl.lo, yl.hi, 5)};
  if (!panel.y_range) f.ax.ylo = std::min(yl.lo, f.yt.front()), f.ax.yhi = std::max(yl.hi, f.yt.back());
  f.ax.xlo = std::min(xl.lo, f.xt.front()), f.ax.xhi = std::max(xl.hi, f.xt.back());
  if (f.xt.size() > 1) f.xs = f.xt[1] - f.xt[0];
  if (f.yt.size() > 1) f.ys = f.yt[1] - f.yt[0];
  return f;
}

// Lines on whole pixels plus half a pixel, so that a 1 px line covers one pixel column or row instead of two grey
// ones; the 1e-9 tolerance keeps a tick that sits on a limit up to rounding.
void DrawGridAndTicks(cairo_t* cr, const Frame& f) {
  const Axes& ax = f.ax;
  cairo_set_line_width(cr, 1);
  for (double t : f.xt) {
    if (t < ax.xlo - 1e-9 * f.xs || t > ax.xhi + 1e-9 * f.xs) continue;
    const double x = std::round(ax.X(t)) + 0.5;
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, x, ax.y0), cairo_line_to(cr, x, ax.y0 + ax.h), cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_move_to(cr, x, ax.y0 + ax.h), cairo_line_to(cr, x, ax.y0 + ax.h + 5), cairo_stroke(cr);
    Text(cr, TickLabel(t, f.xs), x, ax.y0 + ax.h + 8, 12, 0.5, 0);
  }
  for (double t : f.yt) {
    if (t < ax.ylo - 1e-9 * f.ys || t > ax.yhi + 1e-9 * f.ys) continue;
    const double y = std::round(ax.Y(t)) + 0.5;
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, ax.x0, y), cairo_line_to(cr, ax.x0 + ax.w, y), cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_move_to(cr, ax.x0 - 5, y), cairo_line_to(cr, ax.x0, y), cairo_stroke(cr);
    Text(cr, TickLabel(t, f.ys), ax.x0 - 8, y, 12, 1, 0.5);
  }
}

// Drawn after the grid so that it covers the grid lines' ends.
void DrawFrame(cairo_t* cr, const Axes& ax) {
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, std::round(ax.x0) + 0.5, std::round(ax.y0) + 0.5, std::round(ax.w), std::round(ax.h));
  cairo_stroke(cr);
}

// The title above the plot area, the x label below the tick labels, the y label turned along the left edge.
void DrawLabels(cairo_t* cr, const Panel& panel, const Axes& ax, double px, double py) {
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  Text(cr, panel.title, ax.x0 + ax.w / 2, py + 10, 15, 0.5, 0, true);
  Text(cr, panel.x_label, ax.x0 + ax.w / 2, ax.y0 + ax.h + 30, 13, 0.5, 0);
  cairo_save(cr);
  cairo_translate(cr, px + 18, ax.y0 + ax.h / 2);
  cairo_rotate(cr, -std::numbers::pi / 2);
  Text(cr, panel.y_label, 0, 0, 13, 0.5, 0.5);
  cairo_restore(cr);
}

// One filled polygon per run of points where x, lo and hi are all finite; a band not matching x in size is skipped.
void DrawBand(cairo_t* cr, const Series& s, const Axes& ax) {
  if (s.lo.size() != s.x.size() || s.hi.size() != s.x.size()) return;
  ForEachRun(
      s.x.size(), [&](size_t i) { return std::isfinite(s.x[i]) && std::isfinite(s.lo[i]) && std::isfinite(s.hi[i]); },
      [&](size_t b, size_t e) {
        cairo_move_to(cr, ax.X(s.x[b]), ax.Y(s.hi[b]));
        for (size_t i = b + 1; i < e; ++i) cairo_line_to(cr, ax.X(s.x[i]), ax.Y(s.hi[i]));
        for (size_t i = e; i-- > b;) cairo_line_to(cr, ax.X(s.x[i]), ax.Y(s.lo[i]));
        cairo_close_path(cr);
        cairo_set_source_rgba(cr, s.color.r, s.color.g, s.color.b, 0.22);
        cairo_fill(cr);
      });
}

// One polyline per run of finite points, so a NaN breaks the line.
void DrawLine(cairo_t* cr, const Series& s, const Axes& ax) {
  const size_t n = std::min(s.x.size(), s.y.size());
  cairo_set_source_rgb(cr, s.color.r, s.color.g, s.color.b);
  cairo_set_line_width(cr, 2);
  ForEachRun(
      n, [&](size_t i) { return std::isfinite(s.x[i]) && std::isfinite(s.y[i]); },
      [&](size_t b, size_t e) {
        if (e - b == 1) {  // a lone point still shows
          cairo_arc(cr, ax.X(s.x[b]), ax.Y(s.y[b]), 2.5, 0, 2 * std::numbers::pi);
          cairo_fill(cr);
          return;
        }
        cairo_move_to(cr, ax.X(s.x[b]), ax.Y(s.y[b]));
        for (size_t i = b + 1; i < e; ++i) cairo_line_to(cr, ax.X(s.x[i]), ax.Y(s.y[i]));
        cairo_stroke(cr);
      });
}

// Every band before any line, so that no band veils another series' line.
void DrawSeries(cairo_t* cr, const Panel& panel, const Axes& ax) {
  cairo_save(cr);
  cairo_rectangle(cr, ax.x0 - 2, ax.y0 - 2, ax.w + 4, ax.h + 4);  // a line on a limit (success 1.0) stays whole
  cairo_clip(cr);
  for (const Series& s : panel.series) DrawBand(cr, s, ax);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (const Series& s : panel.series) DrawLine(cr, s, ax);
  cairo_restore(cr);
}

constexpr double kLegendRow = 20, kLegendSample = 26, kLegendPad = 8;  // row pitch, line sample length, padding

// The top-left of a bw x bh legend box in the corner (10 px inside the plot area) that covers the fewest data
// points (y, lo and hi, with a 6 px margin); ties go to the first of top-left, top-right, bottom-left, bottom-right.
std::pair<double, double> LegendCorner(const Panel& panel, const Axes& ax, double bw, double bh) {
  const std::array<std::pair<double, double>, 4> corners = {{{ax.x0 + 10, ax.y0 + 10},
                                                             {ax.x0 + ax.w - bw - 10, ax.y0 + 10},
                                                             {ax.x0 + 10, ax.y0 + ax.h - bh - 10},
                                                             {ax.x0 + ax.w - bw - 10, ax.y0 + ax.h - bh - 10}}};
  size_t best = 0, best_hits = std::numeric_limits<size_t>::max();
  for (size_t c = 0; c < corners.size(); ++c) {
    const auto [lx, ly] = corners[c];
    size_t hits = 0;
    for (const Series& s : panel.series) {
      for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
        for (double v : {s.y[i], s.lo.size() > i ? s.lo[i] : NAN, s.hi.size() > i ? s.hi[i] : NAN}) {
          if (!std::isfinite(v) || !std::isfinite(s.x[i])) continue;
          const double x = ax.X(s.x[i]), y = ax.Y(v);
          hits += x >= lx - 6 && x <= lx + bw + 6 && y >= ly - 6 && y <= ly + bh + 6;
        }
      }
    }
    if (hits < best_hits) best = c, best_hits = hits;
  }
  return corners[best];
}

// One legend row at height cy in the box starting at lx; a band swatch under the line sample when the series has
// a band.
void DrawLegendRow(cairo_t* cr, const Series& s, double lx, double cy) {
  const PlotColor& c = s.color;
  if (!s.lo.empty()) {
    cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.22);
    cairo_rectangle(cr, lx + kLegendPad, cy - 6, kLegendSample, 12);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, c.r, c.g, c.b);
  cairo_set_line_width(cr, 2.5);
  cairo_move_to(cr, lx + kLegendPad, cy), cairo_line_to(cr, lx + kLegendPad + kLegendSample, cy), cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  Text(cr, s.label, lx + kLegendPad * 2 + kLegendSample, cy, 12, 0, 0.5);
}

// Only labelled series get a row; a panel without any has no legend.
void DrawLegend(cairo_t* cr, const Panel& panel, const Axes& ax) {
  std::vector<const Series*> shown;
  for (const Series& s : panel.series) {
    if (!s.label.empty()) shown.push_back(&s);
  }
  if (shown.empty()) return;
  double text_w = 0;
  for (const Series* s : shown) text_w = std::max(text_w, TextWidth(cr, s->label, 12));
  const double bw = kLegendPad * 3 + kLegendSample + text_w, bh = kLegendPad * 2 + kLegendRow * shown.size() - 4;
  const auto [lx, ly] = LegendCorner(panel, ax, bw, bh);
  cairo_rectangle(cr, std::round(lx) + 0.5, std::round(ly) + 0.5, std::round(bw), std::round(bh));
  cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
  cairo_set_line_width(cr, 1);
  cairo_stroke(cr);
  for (size_t k = 0; k < shown.size(); ++k) DrawLegendRow(cr, *shown[k], lx, ly + kLegendPad + kLegendRow * k + 8);
}

void DrawPanel(cairo_t* cr, const Panel& panel, double px, double py, double pw, double ph) {
  const Frame f = LayOutFrame(panel, px, py, pw, ph);
  DrawGridAndTicks(cr, f);
  DrawFrame(cr, f.ax);
  DrawLabels(cr, panel, f.ax, px, py);
  DrawSeries(cr, panel, f.ax);
  DrawLegend(cr, panel, f.ax);
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
  const double first = std::floor(lo / step + 1e-9), last = std::ceil(hi / step - 1e-9);
  std::vector<double> ticks;
  for (double k = first; k <= last; ++k) ticks.push_back(k * step);
  return ticks;
}

std::string TickLabel(double value, double spacing) {
  if (std::abs(value) < 1e-12 * std::max(1.0, spacing)) return "0";
  auto decimals = [](double step) { return std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9))); };
  if (spacing >= 1e5 && std::abs(value) >= 1e6) return fmt::format("{:.{}f}M", value / 1e6, decimals(spacing / 1e6));
  if (spacing >= 100 && std::abs(value) >= 1e3) return fmt::format("{:.{}f}k", value / 1e3, decimals(spacing / 1e3));
  return fmt::format("{:.{}f}", value, decimals(spacing));
}

std::pair<int, int> FigureSize(const Figure& fig) {
  const int cols = std::max(1, fig.columns);
  const int rows = (static_cast<int>(fig.panels.size()) + cols - 1) / cols;
  return {cols * fig.panel_width, std::max(1, rows) * fig.panel_height + (fig.title.empty() ? 0 : kTitleHeight)};
}

void WriteFigurePng(const Figure& fig, const std::string& png_path) {
  const auto [width, height] = FigureSize(fig);
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height), cairo_surface_destroy);
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(surface.get()), cairo_destroy);
  cairo_set_source_rgb(cr.get(), 1, 1, 1);
  cairo_paint(cr.get());
  const double top = fig.title.empty() ? 0 : kTitleHeight;
  if (!fig.title.empty()) {
    cairo_set_source_rgb(cr.get(), 0.05, 0.05, 0.05);
    Text(cr.get(), fig.title, width / 2.0, 14, 18, 0.5, 0, true);
  }
  const int cols = std::max(1, fig.columns);
  for (size_t i = 0; i < fig.panels.size(); ++i) {
    const double px = (i % cols) * fig.panel_width, py = top + (i / cols) * fig.panel_height;
    DrawPanel(cr.get(), fig.panels[i], px, py, fig.panel_width, fig.panel_height);
  }
  cairo_surface_flush(surface.get());
  if (const cairo_status_t st = cairo_status(cr.get()); st != CAIRO_STATUS_SUCCESS) {
    throw PlotError(fmt::format("cannot draw plot '{}': {}", png_path, cairo_status_to_string(st)));
  }
  // Encoded in memory, then written whole by the atomic writer: a reader never sees a half-written PNG, and a full
  // disk leaves the previous plot.
  std::string png;
  const auto append = [](void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
  };
  if (const cairo_status_t st = cairo_surface_write_to_png_stream(surface.get(), append, &png);
      st != CAIRO_STATUS_SUCCESS) {
    throw PlotError(fmt::format("cannot encode plot '{}': {}", png_path, cairo_status_to_string(st)));
  }
  try {
    nn::WriteFileAtomically(png_path, png);
  } catch (const nn::FileWriteError& e) {
    throw PlotError(std::string("cannot write ") + e.what());
  }
}

}  // namespace gridppo::tools
