// Pictures: a tiny training run (the built `gridppo`, path from GRIDPPO_CLI) -> its run directory, learning_curve.png
// and an episode GIF of its policy -> decoded again with libpng and giflib (size, frame count, delays, colours);
// plus the plot helpers (ticks, labels, CSV columns), the GIF palette round trip and the reproduce figure.
#include <gif_lib.h>
#include <gtest/gtest.h>

#include "cli_runner.h"
#include <png.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tools/gif_writer.h"
#include "tools/learning_curve.h"
#include "tools/plot.h"

namespace {
using gridppo::testing_cli::Result;
using gridppo::testing_cli::RunCli;
using gridppo::testing_cli::Slurp;
namespace fs = std::filesystem;

struct Rgb8 {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  std::array<int, 3> At(int x, int y) const {
    const uint8_t* p = rgb.data() + (static_cast<size_t>(y) * width + x) * 3;
    return {p[0], p[1], p[2]};
  }
  size_t Count(std::array<int, 3> c, int tolerance) const {
    size_t n = 0;
    for (size_t i = 0; i < rgb.size(); i += 3) {
      n += std::abs(rgb[i] - c[0]) <= tolerance && std::abs(rgb[i + 1] - c[1]) <= tolerance &&
           std::abs(rgb[i + 2] - c[2]) <= tolerance;
    }
    return n;
  }
};

Rgb8 ReadPng(const std::string& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  Rgb8 out;
  if (!png_image_begin_read_from_file(&img, path.c_str())) {
    ADD_FAILURE() << "libpng cannot read " << path << ": " << img.message;
    return out;
  }
  img.format = PNG_FORMAT_RGB;
  out.width = static_cast<int>(img.width);
  out.height = static_cast<int>(img.height);
  out.rgb.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgb.data(), 0, nullptr)) {
    ADD_FAILURE() << "libpng cannot decode " << path << ": " << img.message;
  }
  return out;
}

struct Gif {
  int width = 0, height = 0;
  std::vector<Rgb8> frames;
  std::vector<int> delays_cs;
};

Gif ReadGif(const std::string& path) {
  Gif out;
  int error = 0;
  GifFileType* gif = DGifOpenFileName(path.c_str(), &error);
  if (!gif) {
    ADD_FAILURE() << "giflib cannot open " << path << ": " << GifErrorString(error);
    return out;
  }
  if (DGifSlurp(gif) != GIF_OK) {
    ADD_FAILURE() << "giflib cannot decode " << path << ": " << GifErrorString(gif->Error);
    DGifCloseFile(gif, &error);
    return out;
  }
  out.width = gif->SWidth;
  out.height = gif->SHeight;
  for (int i = 0; i < gif->ImageCount; ++i) {
    const SavedImage& im = gif->SavedImages[i];
    const ColorMapObject* map = im.ImageDesc.ColorMap ? im.ImageDesc.ColorMap : gif->SColorMap;
    Rgb8 f;
    f.width = im.ImageDesc.Width;
    f.height = im.ImageDesc.Height;
    for (int k = 0; k < f.width * f.height; ++k) {
      const GifColorType c = map->Colors[im.RasterBits[k]];
      f.rgb.insert(f.rgb.end(), {c.Red, c.Green, c.Blue});
    }
    out.frames.push_back(std::move(f));
    GraphicsControlBlock gcb{};
    out.delays_cs.push_back(DGifSavedExtensionToGCB(gif, i, &gcb) == GIF_OK ? gcb.DelayTime : -1);
  }
  DGifCloseFile(gif, &error);
  return out;
}

// --- Plot helpers ----------------------------------------------------------------------------------------------

TEST(Plot, NiceTicksAreRoundAndCoverTheRange) {
  EXPECT_EQ(gridppo::tools::NiceTicks(0, 10000, 6), (std::vector<double>{0, 2000, 4000, 6000, 8000, 10000}));
  EXPECT_EQ(gridppo::tools::NiceTicks(0.03, 0.97, 5), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1}));
  const std::vector<double> t = gridppo::tools::NiceTicks(-3.7, 12.2, 5);
  EXPECT_LE(t.front(), -3.7);
  EXPECT_GE(t.back(), 12.2);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 5);
}

TEST(Plot, TickLabelsUseTheSpacingsPrecision) {
  using gridppo::tools::TickLabel;
  EXPECT_EQ(TickLabel(20000, 2000), "20k");
  EXPECT_EQ(TickLabel(1.5e6, 5e5), "1.5M");
  EXPECT_EQ(TickLabel(2500, 500), "2.5k");
  EXPECT_EQ(TickLabel(0.25, 0.05), "0.25");
  EXPECT_EQ(TickLabel(0.6000000000000001, 0.2), "0.6");
  EXPECT_EQ(TickLabel(40, 20), "40");
  EXPECT_EQ(TickLabel(-1e-17, 0.2), "0");
}

std::string WriteCsv(const std::string& name, const std::string& text) {
  const std::string path = gridppo::test::TempPath(name);
  std::ofstream(path) << text;
  return path;
}

// 60 updates; ep_rew_mean and friends are empty before the first episode ends, as SB3 leaves them.
std::string SyntheticProgress(bool with_data) {
  std::string csv = "time/iterations,time/total_timesteps,rollout/ep_rew_mean,rollout/ep_len_mean,rollout/success_rate\n";
  for (int i = 1; i <= 60; ++i) {
    if (i <= 3 || !with_data) {
      csv += std::to_string(i) + "," + std::to_string(i * 2048) + ",,,\n";
    } else {
      const double s = 1 - std::exp(-i / 15.0);
      csv += std::to_string(i) + "," + std::to_string(i * 2048) + "," + std::to_string(s * 0.9) + "," +
             std::to_string(400 * (1 - s) + 20) + "," + std::to_string(s) + "\n";
    }
  }
  return csv;
}

TEST(LearningCurve, ReadsNamedColumnsWithEmptyCellsAsNaN) {
  const std::string path = WriteCsv("cols.csv", SyntheticProgress(true));
  const auto cols = gridppo::tools::ReadProgressColumns(path, {"rollout/success_rate", "time/total_timesteps"});
  ASSERT_EQ(cols.size(), 2u);
  ASSERT_EQ(cols[0].size(), 60u);
  EXPECT_TRUE(std::isnan(cols[0][0]));
  EXPECT_NEAR(cols[0][59], 1 - std::exp(-4.0), 1e-6);
  EXPECT_EQ(cols[1][59], 60 * 2048);
  try {
    gridppo::tools::ReadProgressColumns(path, {"rollout/ep_rew_mean", "train/loss"});
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "progress file '" + path + "' has no column 'train/loss'");
  }
  try {
    gridppo::tools::WriteLearningCurve(gridppo::test::TempPath("nowhere.csv"), gridppo::test::TempPath("x.png"));
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot read progress file '" + gridppo::test::TempPath("nowhere.csv") + "' (No such file or directory)");
  }
  std::remove(path.c_str());
}

TEST(LearningCurve, DrawsTheThreeCurves) {
  const std::string with = WriteCsv("with.csv", SyntheticProgress(true));
  const std::string without = WriteCsv("without.csv", SyntheticProgress(false));
  gridppo::tools::WriteLearningCurve(with, gridppo::test::TempPath("with.png"));
  gridppo::tools::WriteLearningCurve(without, gridppo::test::TempPath("without.png"));
  const Rgb8 a = ReadPng(gridppo::test::TempPath("with.png")), b = ReadPng(gridppo::test::TempPath("without.png"));
  EXPECT_EQ(a.width, 1000);
  EXPECT_EQ(a.height, 944);
  EXPECT_EQ(b.width, 1000);
  EXPECT_EQ(b.height, 944);
  // Each series' colour: only its legend sample when the cells are empty, a long line when they are not.
  for (int k : {0, 2, 1}) {
    const gridppo::tools::PlotColor c = gridppo::tools::kPalette[k];
    const std::array<int, 3> rgb = {static_cast<int>(std::lround(c.r * 255)), static_cast<int>(std::lround(c.g * 255)),
                                    static_cast<int>(std::lround(c.b * 255))};
    EXPECT_GT(a.Count(rgb, 6), b.Count(rgb, 6) + 500) << "palette colour " << k;
  }
  for (const std::string& p : {with, without, gridppo::test::TempPath("with.png"), gridppo::test::TempPath("without.png")}) std::remove(p.c_str());
}

TEST(LearningCurve, UnwritableOutputNamesTheFile) {
  const std::string csv = WriteCsv("unwritable.csv", SyntheticProgress(true));
  const std::string png = gridppo::test::TempPath("no_such_dir") + "/curve.png";
  try {
    gridppo::tools::WriteLearningCurve(csv, png);
    ADD_FAILURE() << "no throw";
  } catch (const gridppo::tools::PlotError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot write " + png + ": ", 0), 0u) << e.what();
  }
  std::remove(csv.c_str());
}

// --- GIF writer ------------------------------------------------------------------------------------------------

TEST(GifWriter, SceneColoursRoundTripExactly) {
  // Minigrid's tile colours and their 30 % highlight, as engine/render.cc draws them.
  const std::vector<std::array<int, 3>> scene = {{0, 0, 0},   {100, 100, 100}, {0, 255, 0},   {255, 0, 0},
                                                 {76, 76, 76}, {146, 146, 146}, {76, 255, 76}, {255, 76, 76}};
  gridppo::engine::Image img;
  img.width = static_cast<int>(scene.size());
  img.height = 3;
  for (int y = 0; y < img.height; ++y) {
    for (const auto& c : scene) img.rgb.insert(img.rgb.end(), {uint8_t(c[0]), uint8_t(c[1]), uint8_t(c[2])});
  }
  const std::string path = gridppo::test::TempPath("roundtrip.gif");
  {
    gridppo::tools::GifWriter gif(path, img.width, img.height);
    gif.AddFrame(img, 7);
    gif.AddFrame(img, 30);
    gif.Close();
    EXPECT_EQ(gif.frames(), 2);
  }
  const Gif g = ReadGif(path);
  ASSERT_EQ(g.frames.size(), 2u);
  EXPECT_EQ(g.width, img.width);
  EXPECT_EQ(g.height, 3);
  EXPECT_EQ(g.delays_cs, (std::vector<int>{7, 30}));
  EXPECT_EQ(g.frames[1].rgb, img.rgb);
  std::remove(path.c_str());
  try {
    gridppo::tools::GifWriter bad(gridppo::test::TempPath("no_such_dir") + "/x.gif", 4, 4);
    ADD_FAILURE() << "no throw";
  } catch (const gridppo::tools::GifError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write " + gridppo::test::TempPath("no_such_dir") +
                                         "/x.gif: cannot create a temporary file: No such file or directory");
  }
}

// --- A tiny run, its pictures and an animation of its policy ------------------------------------------------------

class TinyRun : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(gridppo::test::TempPath("tiny_run"));
    fs::remove_all(*dir_);
    result_ = new Result(RunCli(
        "train --set env.size=5 --set env.wall_prob=0 --set env.max_steps=100 --set ppo.n_steps=64 "
        "--set run.total_timesteps=512 --set run.eval_episodes=20 --quiet --out '" + *dir_ + "'"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete result_;
  }
  static std::string* dir_;
  static Result* result_;
};
std::string* TinyRun::dir_ = nullptr;
Result* TinyRun::result_ = nullptr;

TEST_F(TinyRun, RunDirectoryHasAllItsFiles) {
  ASSERT_EQ(result_->code, 0) << result_->err;
  const fs::path d(*dir_);
  for (const char* f : {"config.toml", "progress.csv", "eval.json", "learning_curve.png", "summary.md",
                        "checkpoints/latest.safetensors", "checkpoints/best.safetensors"}) {
    EXPECT_TRUE(fs::is_regular_file(d / f)) << f;
    EXPECT_GT(fs::exists(d / f) ? fs::file_size(d / f) : 0, 0u) << f;
  }
  const auto eval = nlohmann::json::parse(Slurp((d / "eval.json").string()));
  EXPECT_EQ(eval["episodes"], 20);
  EXPECT_NE(Slurp((d / "config.toml").string()).find("size = 5"), std::string::npos);
  const auto cols = gridppo::tools::ReadProgressColumns((d / "progress.csv").string(), {"time/total_timesteps"});
  ASSERT_FALSE(cols[0].empty());
  EXPECT_EQ(cols[0].back(), 512);
  const Rgb8 curve = ReadPng((d / "learning_curve.png").string());
  EXPECT_EQ(curve.width, 1000);
  EXPECT_EQ(curve.height, 944);
}

TEST_F(TinyRun, EpisodeGifHasOneFramePerStateWithTheAgentAndTheGoal) {
  ASSERT_EQ(result_->code, 0) << result_->err;
  const std::string gif_path = gridppo::test::TempPath("episode.gif");
  const Result r = RunCli("render --checkpoint '" + *dir_ + "' --episodes 3 --out '" + gif_path + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"((\d+) frames, 3 episodes.*episode lengths (\d+) (\d+) (\d+))")))
      << r.out;
  const std::vector<int> lengths = {std::stoi(m[2]), std::stoi(m[3]), std::stoi(m[4])};
  const int max_steps = 100;  // env.max_steps of the tiny run
  for (int len : lengths) {
    EXPECT_GE(len, 1);
    EXPECT_LE(len, max_steps);
  }
  // The start of each episode, then one frame after every action.
  const size_t frames = std::accumulate(lengths.begin(), lengths.end(), 0) + lengths.size();
  EXPECT_EQ(std::stoul(m[1]), frames);
  const Gif g = ReadGif(gif_path);
  ASSERT_EQ(g.frames.size(), frames);
  EXPECT_EQ(g.width, 5 * 32);
  EXPECT_EQ(g.height, 5 * 32 + 44);
  // Each episode's last frame is held; every other frame has the step delay.
  size_t last = 0;
  std::vector<int> want(frames, 20);
  for (int len : lengths) last += len + 1, want[last - 1] = 100;
  EXPECT_EQ(g.delays_cs, want);
  // The first frame: the agent (red) and the goal (green) are drawn; the caption strip is dark.
  const Rgb8& first = g.frames[0];
  EXPECT_GT(first.Count({255, 0, 0}, 0) + first.Count({255, 76, 76}, 0), 50u);
  EXPECT_GT(first.Count({0, 255, 0}, 0) + first.Count({76, 255, 76}, 0), 200u);
  EXPECT_EQ(first.At(2, 5 * 32 + 42), (std::array<int, 3>{28, 28, 32}));
  std::remove(gif_path.c_str());
}

TEST_F(TinyRun, StochasticEpisodesAreReproducible) {
  ASSERT_EQ(result_->code, 0) << result_->err;
  const std::string a = gridppo::test::TempPath("sto_a.gif"), b = gridppo::test::TempPath("sto_b.gif");
  for (const std::string& p : {a, b}) {
    const Result r = RunCli("render --checkpoint '" + *dir_ + "' --episodes 2 --stochastic --seed 11 --out '" + p + "'");
    ASSERT_EQ(r.code, 0) << r.err;
  }
  EXPECT_EQ(Slurp(a), Slurp(b));
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(RenderLayout, PngHasTheGridSizeAndTheGoalInItsCorner) {
  const std::string path = gridppo::test::TempPath("layout.png");
  const Result r = RunCli("render --seed 3 --tile-px 16 --out '" + path + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const Rgb8 png = ReadPng(path);
  EXPECT_EQ(png.width, 160);
  EXPECT_EQ(png.height, 160);
  // Goal at (8, 8), outside the view of an agent at (1, 1) facing right: plain green.
  EXPECT_EQ(png.At(8 * 16 + 8, 8 * 16 + 8), (std::array<int, 3>{0, 255, 0}));
  std::remove(path.c_str());
}

TEST(Reproduce, WritesOneFigureWithThePhasesCurves) {
  const std::string out = gridppo::test::TempPath("reproduce");
  fs::remove_all(out);
  const Result r = RunCli(
      "reproduce --phases phase1,phase2 --seeds 2 --episodes 10 --set env.size=5 --set env.wall_prob=0 "
      "--set env.max_steps=100 "
      "--set ppo.n_steps=32 --set ppo.batch_size=32 --set run.total_timesteps=512 --quiet --out '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const Rgb8 png = ReadPng(out + "/reproduce.png");
  EXPECT_EQ(png.width, 2 * 760);
  EXPECT_EQ(png.height, 440 + 44);
  // Both phases' colours appear (their lines, bands and legend entries).
  for (int k : {0, 1}) {
    const gridppo::tools::PlotColor c = gridppo::tools::kPalette[k];
    const std::array<int, 3> rgb = {static_cast<int>(std::lround(c.r * 255)), static_cast<int>(std::lround(c.g * 255)),
                                    static_cast<int>(std::lround(c.b * 255))};
    EXPECT_GT(png.Count(rgb, 6), 100u) << "phase " << k;
  }
  fs::remove_all(out);
}

}  // namespace
