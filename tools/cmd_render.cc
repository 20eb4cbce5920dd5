// `gridppo render`: (env options, seed, env index, episode) -> GenerateLayout -> RenderFrame at the start -> PNG.
#include <fmt/format.h>

#include <memory>
#include <string>

#include "engine/layout.h"
#include "engine/render.h"
#include "engine/shortest_path.h"
#include "tools/commands.h"

namespace gridppo::tools {
namespace {

struct RenderOptions {
  uint64_t seed = 0;
  uint64_t env_index = 0;
  uint64_t episode = 0;
  std::string out = "layout.png";
  int tile_px = 32;
  engine::EnvConfig env;
  bool occluded = false;
};

}  // namespace

void RegisterRender(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Draw a generated layout (agent at the start) as a PNG");
  cmd->add_option("--seed", o->seed, "Layout seed")->required();
  cmd->add_option("--env-index", o->env_index, "Env index within the batch")->capture_default_str();
  cmd->add_option("--episode", o->episode, "Episode index of that env")->capture_default_str();
  cmd->add_option("--out", o->out, "Output PNG file")->capture_default_str();
  cmd->add_option("--tile-px", o->tile_px, "Pixels per tile, 4..256")->capture_default_str();
  cmd->add_option("--size", o->env.size, "Grid side including the border")->capture_default_str();
  cmd->add_option("--wall-prob", o->env.wall_prob, "Wall probability of an inner cell")->capture_default_str();
  cmd->add_option("--view-size", o->env.view_size, "Agent view side (odd)")->capture_default_str();
  cmd->add_flag("--occluded", o->occluded, "Highlight only what the agent sees with see_through_walls=false");
  cmd->add_flag("--ensure-solvable", o->env.ensure_solvable, "Redraw layouts with no path to the goal");
  cmd->footer("Example:\n  gridppo render --seed 42 --env-index 3 --out layout.png");
  cmd->callback([o] {
    engine::EnvConfig c = o->env;
    c.see_through_walls = !o->occluded;
    c.Validate();
    const engine::Layout layout = engine::GenerateLayout(c, o->seed, o->env_index, o->episode);
    engine::WritePng(o->out, engine::RenderFrame(layout, 1, 1, 0, c, o->tile_px));
    const auto path = engine::ShortestPath(layout);
    fmt::print("wrote {} ({}x{} px, {} inner walls, shortest path {})\n", o->out, c.size * o->tile_px,
               c.size * o->tile_px, layout.CountInnerWalls(), path ? std::to_string(*path) : "none: unreachable");
  });
}

}  // namespace gridppo::tools
