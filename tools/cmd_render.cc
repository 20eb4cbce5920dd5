// `gridppo render`, two modes:
//   layout:  (env options or --task, seed, env index, episode) -> GenerateLayout / GenerateTaskLayout ->
//            RenderFrame / RenderTaskFrame at the start -> EncodePng -> --out (.png) through the atomic writer.
//   episode: checkpoint -> LoadPolicy (network + frozen VecNormalize) -> one env on the eval seed's layouts, stepped
//            without auto-reset -> per state: RenderFrame + view-cone outline + caption (cairo) -> GifWriter (atomic).
// Either way --out is replaced whole or not at all: a full disk, an error or SIGINT/SIGTERM (polled between frames;
// exit 130/143) leaves the file that was there.
//
// Frames: each episode gives 1 + its length frames (the start, then the state after every action); the last frame
// of an episode is held for --hold-cs instead of being repeated, so the frame count is exactly
// sum(length + 1) over episodes.
#include <cairo.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "engine/cell.h"
#include "engine/grid_batch.h"
#include "engine/layout.h"
#include "engine/obs_encoder.h"
#include "engine/render.h"
#include "engine/shortest_path.h"
#include "engine/step.h"
#include "ppo/checkpoint.h"
#include "ppo/policy_step.h"
#include "ppo/trainer.h"
#include "tools/checkpoint_target.h"
#include "tools/commands.h"
#include "tools/config_options.h"
#include "tools/gif_writer.h"
#include "tools/name_flags.h"
#include "tools/numeric_flags.h"
#include "tools/stop_signal.h"

namespace gridppo::tools {
namespace fs = std::filesystem;
namespace {

constexpr int kCaptionPx = 44;  // text strip under the grid in episode frames
constexpr const char* kActionNames[engine::kNumActions] = {"left", "right", "forward", "pickup",
                                                           "drop", "toggle", "done"};

struct RenderOptions {
  std::optional<uint64_t> seed;
  uint64_t env_index = 0;
  uint64_t episode = 0;
  std::string out;
  int tile_px = 32;
  engine::EnvConfig env;
  bool occluded = false;
  std::string task = "RobotToExit";
  // episode mode
  std::string checkpoint;
  int episodes = 3;
  bool stochastic = false;
  int delay_cs = 20;
  int hold_cs = 100;
};

// One animation frame: the grid as the engine renders it, the outline of the agent's view square, and a caption.
class FrameComposer {
 public:
  FrameComposer(int width_px, int height_px, int tile_px, const engine::EnvConfig& env)
      : width_px_(width_px), height_px_(height_px), tile_px_(tile_px), env_(env) {
    surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width_px, height_px + kCaptionPx);
    cr_ = cairo_create(surface_);
    frame_.width = width_px;
    frame_.height = height_px + kCaptionPx;
    frame_.rgb.resize(static_cast<size_t>(frame_.width) * frame_.height * 3);
  }
  ~FrameComposer() {
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
  }
  FrameComposer(const FrameComposer&) = delete;
  FrameComposer& operator=(const FrameComposer&) = delete;

  // grid: the engine's frame of the state (RenderFrame or RenderTaskFrame).
  const engine::Image& Compose(const engine::Image& grid, int ax, int ay, int dir, const std::string& line1,
                               const std::string& line2) {
    cairo_surface_flush(surface_);
    uint8_t* data = cairo_image_surface_get_data(surface_);
    const int stride = cairo_image_surface_get_stride(surface_);
    for (int y = 0; y < grid.height; ++y) {
      auto* row = reinterpret_cast<uint32_t*>(data + static_cast<size_t>(y) * stride);
      for (int x = 0; x < grid.width; ++x) {
        const uint8_t* p = grid.Pixel(x, y);
        row[x] = static_cast<uint32_t>(p[0]) << 16 | static_cast<uint32_t>(p[1]) << 8 | p[2];
      }
    }
    cairo_surface_mark_dirty(surface_);
    // The view square: view_size cells ahead (agent on the middle of its back row), clipped to the grid.
    constexpr int kDx[4] = {1, 0, -1, 0}, kDy[4] = {0, 1, 0, -1};
    const int v = env_.view_size, h = v / 2, w = env_.Width(), hh = env_.Height();
    int x0 = w, y0 = hh, x1 = -1, y1 = -1;
    for (int f : {0, v - 1}) {
      for (int r : {-h, h}) {
        const int wx = ax + f * kDx[dir] - r * kDy[dir], wy = ay + f * kDy[dir] + r * kDx[dir];
        x0 = std::min(x0, wx), x1 = std::max(x1, wx), y0 = std::min(y0, wy), y1 = std::max(y1, wy);
      }
    }
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, w - 1), y1 = std::min(y1, hh - 1);
    cairo_set_source_rgb(cr_, 1.0, 210 / 255.0, 0);
    cairo_set_line_width(cr_, 2);
    cairo_rectangle(cr_, x0 * tile_px_ + 1, y0 * tile_px_ + 1, (x1 - x0 + 1) * tile_px_ - 2,
                    (y1 - y0 + 1) * tile_px_ - 2);
    cairo_stroke(cr_);
    // Caption.
    cairo_set_source_rgb(cr_, 28 / 255.0, 28 / 255.0, 32 / 255.0);
    cairo_rectangle(cr_, 0, height_px_, width_px_, kCaptionPx);
    cairo_fill(cr_);
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
    cairo_set_source_rgb(cr_, 235 / 255.0, 235 / 255.0, 235 / 255.0);
    ShowFitted(line1, height_px_ + 17);
    cairo_set_source_rgb(cr_, 1.0, 190 / 255.0, 70 / 255.0);
    ShowFitted(line2, height_px_ + 36);
    cairo_surface_flush(surface_);
    for (int y = 0; y < frame_.height; ++y) {
      const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride);
      for (int x = 0; x < frame_.width; ++x) {
        uint8_t* p = frame_.rgb.data() + (static_cast<size_t>(y) * frame_.width + x) * 3;
        p[0] = static_cast<uint8_t>(row[x] >> 16), p[1] = static_cast<uint8_t>(row[x] >> 8);
        p[2] = static_cast<uint8_t>(row[x]);
      }
    }
    return frame_;
  }

 private:
  // 13 px text, shrunk (down to 7 px) when a small grid leaves too little width.
  void ShowFitted(const std::string& text, double baseline) {
    cairo_set_font_size(cr_, 13);
    cairo_text_extents_t e;
    cairo_text_extents(cr_, text.c_str(), &e);
    const double room = width_px_ - 12.0;
    if (e.x_advance > room) cairo_set_font_size(cr_, std::max(7.0, 13 * room / e.x_advance));
    cairo_move_to(cr_, 6, baseline);
    cairo_show_text(cr_, text.c_str());
  }

  int width_px_, height_px_, tile_px_;
  engine::EnvConfig env_;
  cairo_surface_t* surface_;
  cairo_t* cr_;
  engine::Image frame_;
};

void RenderLayout(const RenderOptions& o) {
  if (!o.seed) throw std::invalid_argument("render needs --seed S (draw a layout) or --checkpoint RUN (animate a policy)");
  engine::EnvConfig c = o.env;
  c.see_through_walls = !o.occluded;
  const auto task = engine::TaskFromName(o.task);
  if (!task) throw std::invalid_argument(fmt::format("--task: unknown task id '{}'", o.task));
  c.task = *task;
  c.Validate();
  const std::string out = o.out.empty() ? "layout.png" : o.out;
  if (fs::path(out).extension() != ".png") {
    throw std::invalid_argument(fmt::format("--out must name a .png file without --checkpoint (got '{}')", out));
  }
  if (c.IsCellTask()) {
    const engine::TaskLayout l = engine::GenerateTaskLayout(c.task, *o.seed, o.env_index, o.episode);
    ppo::WriteRunFile(out, engine::EncodePng(engine::RenderTaskFrame(l, c, o.tile_px)));
    const engine::ShortestPathResult path = engine::ShortestPath(c.task, l);
    fmt::print("wrote {} ({}x{} px, {}, shortest path {})\n", out, l.width * o.tile_px, l.height * o.tile_px, o.task,
               path.found()                                      ? std::to_string(path.actions)
               : path.status == engine::PathStatus::kUnreachable ? std::string("none: unreachable")
                                                                 : std::string(engine::PathStatusText(path.status)));
    return;
  }
  const engine::Layout layout = engine::GenerateLayout(c, *o.seed, o.env_index, o.episode);
  ppo::WriteRunFile(out, engine::EncodePng(engine::RenderFrame(layout, 1, 1, 0, c, o.tile_px)));
  const auto path = engine::ShortestPath(layout);
  fmt::print("wrote {} ({}x{} px, {} inner walls, shortest path {})\n", out, c.size * o.tile_px, c.size * o.tile_px,
             layout.CountInnerWalls(), path ? std::to_string(*path) : "none: unreachable");
}

// Returns the signal that stopped it (the GIF then was not written), or 0.
int RenderEpisodes(const RenderOptions& o) {
  const std::string out = o.out.empty() ? "episode.gif" : o.out;
  if (fs::path(out).extension() != ".gif") {
    throw std::invalid_argument(fmt::format("--out must name a .gif file with --checkpoint (got '{}')", out));
  }
  const ppo::LoadedPolicy policy_file = ppo::LoadPolicy(ResolveCheckpoint(o.checkpoint).checkpoint);
  const ppo::Config& cfg = policy_file.config;
  ThreadLimit threads(cfg.run.threads);
  const engine::EnvConfig env = cfg.env.Resolved();  // a Minigrid task's own size and occlusion

  const uint64_t seed = o.seed ? *o.seed : static_cast<uint64_t>(ppo::EvalSeed(cfg));
  const nn::ActorCritic& net = policy_file.net;
  const int D = env.ObsSize();
  engine::GridBatch batch(env, 1, seed);
  std::vector<uint8_t> obs(D);
  std::vector<float> raw(D), normed(D);
  nn::Matrix X(D, 1);
  ppo::PolicyStep act;
  act.Reserve(net, 1, ppo::ActOutputs::kActionsOnly);
  nn::PackedPolicy packed;
  const nn::PackedParams policy = packed.Pack(net, net.params().data());

  const int width_px = env.Width() * o.tile_px, height_px = env.Height() * o.tile_px;
  FrameComposer composer(width_px, height_px, o.tile_px, env);
  GifWriter gif(out, width_px, height_px + kCaptionPx);
  const int max_steps = env.MaxSteps();
  std::vector<int> lengths;
  int successes = 0;
  InstallStopSignalHandlers();
  for (int ep = 0; ep < o.episodes; ++ep) {
    batch.episode_index[0] = static_cast<uint64_t>(ep);
    engine::ResetRange(batch, 0, 1, obs.data());
    // RobotToExit's walls never change within an episode; a task's plane (doors, keys) is read at every frame.
    const engine::Layout layout = env.IsCellTask() ? engine::Layout{} : batch.EnvLayout(0);
    auto grid = [&] {
      return env.IsCellTask() ? engine::RenderTaskFrame(batch.EnvTaskLayout(0), env, o.tile_px)
                              : engine::RenderFrame(layout, batch.agent_x[0], batch.agent_y[0], batch.agent_dir[0],
                                                    env, o.tile_px);
    };
    const std::string head = fmt::format("episode {}/{}", ep + 1, o.episodes);
    gif.AddFrame(composer.Compose(grid(), batch.agent_x[0], batch.agent_y[0], batch.agent_dir[0],
                                  fmt::format("{}  step 0/{}", head, max_steps), "start"),
                 o.delay_cs);
    for (int step = 1;; ++step) {
      if (const int sig = StopRequested()) return sig;  // ~GifWriter discards the unfinished file
      for (int i = 0; i < D; ++i) raw[i] = static_cast<float>(obs[i]);
      policy_file.vecnorm.NormalizeObs(raw.data(), normed.data(), 1);
      std::copy(normed.begin(), normed.end(), X.col(0).data());
      act.Act(net, policy, X, {.greedy = !o.stochastic, .seed = seed, .step = static_cast<uint64_t>(step)},
              [ep](int) { return ep; });
      const int action = act.actions()[0];
      const engine::Transition t = engine::StepEnv(batch, 0, static_cast<uint8_t>(action));
      engine::EncodeObs(batch, 0, obs.data());
      const bool done = t.terminated || t.truncated;
      std::string line2 = fmt::format("action: {}", kActionNames[action]);
      const bool reached = t.terminated && t.reward > 0;  // lava (and a task's wrong move) terminate with 0
      if (reached) line2 += "  -> exit reached";
      if (t.terminated && t.reward < 0) line2 += "  -> hit an obstacle (-1)";
      if (t.terminated && t.reward == 0) {
        const bool on_lava = env.IsCellTask() &&
                             batch.Plane(0)[batch.agent_y[0] * batch.plane_stride + batch.agent_x[0]] == engine::kCellLava;
        line2 += on_lava ? "  -> lava" : "  -> ended without reward";
      }
      if (t.truncated) line2 += "  -> time limit";
      gif.AddFrame(composer.Compose(grid(), batch.agent_x[0], batch.agent_y[0], batch.agent_dir[0],
                                    fmt::format("{}  step {}/{}", head, step, max_steps), line2),
                   done ? o.hold_cs : o.delay_cs);
      if (done) {
        lengths.push_back(step);
        successes += reached;
        break;
      }
    }
  }
  gif.Close();
  fmt::print("wrote {} ({}x{} px, {} frames, {} episodes, {} reached the exit; episode lengths {})\n", out, width_px,
             height_px + kCaptionPx, gif.frames(), o.episodes, successes, fmt::join(lengths, " "));
  return 0;
}

}  // namespace

void RegisterRender(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Draw a generated layout as a PNG, or animate a trained policy's episodes as a GIF");
  cmd->add_option("--seed", o->seed, "Layout seed (with --checkpoint: the layout stream, default the run's eval seed)")
      ->check(UnsignedUpTo());
  cmd->add_option("--out", o->out,
                  "Output file, replaced whole or not at all: a .png (default layout.png), or with --checkpoint a "
                  ".gif (default episode.gif)")
      ->check(NonEmpty("a file"));
  cmd->add_option("--tile-px", o->tile_px, "Pixels per tile")->capture_default_str()->check(IntegerIn(4, 256));
  CLI::Option* ckpt = cmd->add_option("--checkpoint", o->checkpoint, "Run directory or .safetensors: animate its policy")
                          ->check(NonEmpty("a run directory or checkpoint"));
  cmd->add_option("--episodes", o->episodes, "Episodes to animate (with --checkpoint)")
      ->capture_default_str()
      ->check(IntegerIn(1, 100));
  cmd->add_flag("--stochastic", o->stochastic, "Sample actions instead of argmax (with --checkpoint)");
  cmd->add_option("--delay-cs", o->delay_cs, "Frame delay in 1/100 s (with --checkpoint)")
      ->capture_default_str()
      ->check(IntegerIn(1, 1000));
  cmd->add_option("--hold-cs", o->hold_cs, "Delay of each episode's last frame (with --checkpoint)")
      ->capture_default_str()
      ->check(IntegerIn(1, 1000));
  // Layout mode only: with --checkpoint the env is the one the policy was trained on.
  const std::vector<CLI::Option*> layout_only = {
      cmd->add_option("--env-index", o->env_index, "Env index within the batch")
          ->capture_default_str()
          ->check(UnsignedUpTo()),
      cmd->add_option("--episode", o->episode, "Episode index of that env")
          ->capture_default_str()
          ->check(UnsignedUpTo()),
      cmd->add_option("--task", o->task, "Task id (env.task): RobotToExit or a Minigrid id")->capture_default_str(),
      cmd->add_option("--size", o->env.size, "Grid side including the border")
          ->capture_default_str()
          ->check(IntegerIn(engine::EnvConfig::kMinSize, engine::EnvConfig::kMaxSize)),
      cmd->add_option("--wall-prob", o->env.wall_prob, "Wall probability of an inner cell")
          ->capture_default_str()
          ->check(FiniteIn(0, 1)),
      cmd->add_option("--view-size", o->env.view_size, "Agent view side (odd)")
          ->capture_default_str()
          ->check(IntegerIn(engine::EnvConfig::kMinViewSize, engine::EnvConfig::kMaxViewSize)),
      cmd->add_flag("--occluded", o->occluded, "Highlight only what the agent sees with see_through_walls=false"),
      cmd->add_flag("--ensure-solvable", o->env.ensure_solvable, "Redraw layouts with no path to the goal"),
  };
  for (CLI::Option* opt : layout_only) ckpt->excludes(opt);
  cmd->footer(
      "Examples:\n"
      "  gridppo render --seed 42 --env-index 3 --out layout.png\n"
      "  gridppo render --seed 1 --task MiniGrid-DoorKey-8x8-v0 --out doorkey.png\n"
      "  gridppo render --checkpoint runs/p4 --episodes 3 --out episode.gif\n"
      "  gridppo render --checkpoint runs/p4/checkpoints/best.safetensors --stochastic --seed 7");
  cmd->callback([o, &exit_code] {
    if (o->checkpoint.empty()) {
      RenderLayout(*o);
    } else if (const int sig = RenderEpisodes(*o)) {
      std::fprintf(stderr, "gridppo: render stopped by signal %d; %s was not written (a file there is unchanged)\n",
                   sig, (o->out.empty() ? std::string("episode.gif") : o->out).c_str());
      exit_code = ExitCodeForSignal(sig);
    }
  });
}

}  // namespace gridppo::tools
