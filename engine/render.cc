// RenderFrame draws each tile from its cell kind and the agent's visibility mask (taken from the obs encoder, so
// the highlight is exactly what the agent observes); WritePng hands the buffer to libpng's simplified API.
#include "engine/render.h"

#include <fmt/format.h>
#include <png.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "engine/grid_batch.h"
#include "engine/obs_encoder.h"

namespace gridppo::engine {
namespace {

struct Rgb {
  double r, g, b;
};

bool InTriangle(double px, double py) {
  // Minigrid's agent triangle, tip to the right, in tile units.
  const double ax = 0.12, ay = 0.19, bx = 0.87, by = 0.50, cx = 0.12, cy = 0.81;
  auto cross = [](double x1, double y1, double x2, double y2, double x3, double y3) {
    return (x2 - x1) * (y3 - y1) - (y2 - y1) * (x3 - x1);
  };
  const double d1 = cross(ax, ay, bx, by, px, py), d2 = cross(bx, by, cx, cy, px, py),
               d3 = cross(cx, cy, ax, ay, px, py);
  const bool neg = d1 < 0 || d2 < 0 || d3 < 0, pos = d1 > 0 || d2 > 0 || d3 > 0;
  return !(neg && pos);
}

}  // namespace

Image RenderFrame(const Layout& layout, int agent_x, int agent_y, int agent_dir, const EnvConfig& config,
                  int tile_px) {
  if (tile_px < 4 || tile_px > 256) throw std::invalid_argument(fmt::format("tile_px must be in [4, 256] (got {})", tile_px));
  const int n = layout.size;
  config.Validate();
  if (n != config.size) throw std::invalid_argument(fmt::format("layout size must be {} (got {})", config.size, n));
  if (agent_x < 1 || agent_x > n - 2 || agent_y < 1 || agent_y > n - 2 || layout.IsWall(agent_x, agent_y)) {
    throw std::invalid_argument(fmt::format("agent position must be a free inner cell (got [{}, {}])", agent_x, agent_y));
  }
  if (agent_dir < 0 || agent_dir > 3) throw std::invalid_argument(fmt::format("agent_dir must be in 0..3 (got {})", agent_dir));
  // Visibility: encode the agent's obs and map every seen view cell back to the world.
  GridBatch batch(config, 1, 0);
  batch.SetEnvLayout(0, layout);
  batch.agent_x[0] = static_cast<uint8_t>(agent_x);
  batch.agent_y[0] = static_cast<uint8_t>(agent_y);
  batch.agent_dir[0] = static_cast<uint8_t>(agent_dir);
  std::vector<uint8_t> obs(config.ObsSize());
  EncodeObs(batch, 0, obs.data());
  std::vector<uint8_t> highlight(static_cast<size_t>(n) * n, 0);
  const int v = config.view_size, h = v / 2;
  constexpr int kDx[4] = {1, 0, -1, 0}, kDy[4] = {0, 1, 0, -1};
  const int dx = kDx[agent_dir], dy = kDy[agent_dir];
  for (int i = 0; i < v; ++i) {
    for (int j = 0; j < v; ++j) {
      if (obs[(i * v + j) * 3] == 0) continue;  // unseen
      const int f = v - 1 - j, r = i - h;
      const int wx = agent_x + f * dx - r * dy, wy = agent_y + f * dy + r * dx;
      if (wx >= 0 && wy >= 0 && wx < n && wy < n) highlight[wy * n + wx] = 1;
    }
  }
  Image img;
  img.width = img.height = n * tile_px;
  img.rgb.assign(static_cast<size_t>(img.width) * img.height * 3, 0);
  constexpr int kSub = 3;
  const double theta = 0.5 * std::numbers::pi * agent_dir;
  const double cos_t = std::cos(-theta), sin_t = std::sin(-theta);
  for (int ty = 0; ty < n; ++ty) {
    for (int tx = 0; tx < n; ++tx) {
      const bool wall = layout.IsWall(tx, ty);
      const bool goal = tx == n - 2 && ty == n - 2;
      const bool agent = tx == agent_x && ty == agent_y;
      for (int py = 0; py < tile_px; ++py) {
        for (int px = 0; px < tile_px; ++px) {
          Rgb sum{0, 0, 0};
          for (int sy = 0; sy < kSub; ++sy) {
            for (int sx = 0; sx < kSub; ++sx) {
              const double fx = (px * kSub + sx + 0.5) / (tile_px * kSub);
              const double fy = (py * kSub + sy + 0.5) / (tile_px * kSub);
              Rgb c{0, 0, 0};
              if (fx <= 0.031 || fy <= 0.031) c = {100, 100, 100};  // grid lines on the tile's top and left
              if (wall) c = {100, 100, 100};
              if (goal) c = {0, 255, 0};
              if (agent) {
                const double x = fx - 0.5, y = fy - 0.5;
                if (InTriangle(0.5 + x * cos_t - y * sin_t, 0.5 + y * cos_t + x * sin_t)) c = {255, 0, 0};
              }
              if (highlight[ty * n + tx]) {
                c = {std::floor(c.r + 0.3 * (255 - c.r)), std::floor(c.g + 0.3 * (255 - c.g)),
                     std::floor(c.b + 0.3 * (255 - c.b))};
              }
              sum = {sum.r + c.r, sum.g + c.g, sum.b + c.b};
            }
          }
          uint8_t* p = img.rgb.data() + ((static_cast<size_t>(ty) * tile_px + py) * img.width + tx * tile_px + px) * 3;
          p[0] = static_cast<uint8_t>(sum.r / (kSub * kSub));
          p[1] = static_cast<uint8_t>(sum.g / (kSub * kSub));
          p[2] = static_cast<uint8_t>(sum.b / (kSub * kSub));
        }
      }
    }
  }
  return img;
}

void WritePng(const std::string& path, const Image& image) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&png, path.c_str(), 0, image.rgb.data(), image.width * 3, nullptr)) {
    const std::string why = png.message[0] ? png.message : "unknown error";
    png_image_free(&png);
    throw std::runtime_error(fmt::format("cannot write PNG '{}': {}", path, why));
  }
}

}  // namespace gridppo::engine
