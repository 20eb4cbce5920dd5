// GifWriter: palette built once; per frame every pixel -> palette index (a hash lookup; the scene has a few hundred
// distinct colours) -> graphics control extension (delay) -> image descriptor -> rows -> Output -> the atomic file.
#include "tools/gif_writer.h"

#include <fmt/format.h>
#include <gif_lib.h>

#include <algorithm>
#include <array>
#include <limits>

namespace gridppo::tools {
namespace {

using Rgb = std::array<int, 3>;

std::vector<uint8_t> BuildPalette() {
  // The render's colours (engine/render.cc: tiles, 30 % highlight towards white) and the caption's (cmd_render.cc).
  const Rgb black{0, 0, 0}, grey{100, 100, 100}, green{0, 255, 0}, red{255, 0, 0};
  auto lighten = [](Rgb c) {
    for (int& v : c) v = v + static_cast<int>(0.3 * (255 - v));
    return c;
  };
  const Rgb hblack = lighten(black), hgrey = lighten(grey), hgreen = lighten(green), hred = lighten(red);
  const Rgb white{255, 255, 255}, cone{255, 210, 0}, caption{28, 28, 32}, text{235, 235, 235}, accent{255, 190, 70};
  std::vector<Rgb> colors = {black, grey, green, red, hblack, hgrey, hgreen, hred, white, cone, caption, text, accent};
  // 3x3 supersampling mixes neighbours in ninths; text and outlines blend into the caption or the tiles.
  const std::pair<Rgb, Rgb> edges[] = {{black, red},  {hblack, hred},   {black, grey},     {hblack, hgrey},
                                       {green, red},  {caption, text},  {caption, accent}, {hblack, cone}};
  for (const auto& [a, b] : edges) {
    for (int k = 1; k < 9; ++k) {
      colors.push_back({a[0] + (b[0] - a[0]) * k / 9, a[1] + (b[1] - a[1]) * k / 9, a[2] + (b[2] - a[2]) * k / 9});
    }
  }
  for (int r = 0; r < 5; ++r) {
    for (int g = 0; g < 5; ++g) {
      for (int b = 0; b < 5; ++b) colors.push_back({r * 255 / 4, g * 255 / 4, b * 255 / 4});
    }
  }
  for (int k = 0; colors.size() < GifWriter::kPaletteSize; ++k) {
    const int v = 8 + k * 8;
    colors.push_back({std::min(v, 255), std::min(v, 255), std::min(v, 255)});
  }
  colors.resize(GifWriter::kPaletteSize);
  std::vector<uint8_t> out;
  for (const Rgb& c : colors) {
    for (int v : c) out.push_back(static_cast<uint8_t>(v));
  }
  return out;
}

}  // namespace

const std::vector<uint8_t>& GifWriter::Palette() {
  static const std::vector<uint8_t> palette = BuildPalette();
  return palette;
}

void GifWriter::Fail(const char* what, int error) {
  if (!write_error_.empty()) throw GifError("cannot write " + write_error_);
  const char* why = GifErrorString(error);
  throw GifError(fmt::format("cannot {} GIF '{}': {}", what, path_, why ? why : "unknown error"));
}

GifWriter::GifWriter(const std::string& path, int width, int height) : path_(path), width_(width), height_(height) {
  if (width < 1 || height < 1 || width > 65535 || height > 65535) {
    throw std::invalid_argument(fmt::format("GIF size must be in [1, 65535] (got {}x{})", width, height));
  }
  try {
    out_ = std::make_unique<nn::AtomicFileWriter>(path);
  } catch (const nn::FileWriteError& e) {
    throw GifError(std::string("cannot write ") + e.what());
  }
  int error = 0;
  gif_ = EGifOpen(this, &GifWriter::Output, &error);
  if (!gif_) Fail("create", error);
  EGifSetGifVersion(gif_, true);
  std::array<GifColorType, kPaletteSize> colors;
  const std::vector<uint8_t>& p = Palette();
  for (int i = 0; i < kPaletteSize; ++i) colors[i] = {p[3 * i], p[3 * i + 1], p[3 * i + 2]};
  ColorMapObject* map = GifMakeMapObject(kPaletteSize, colors.data());
  const int ok = map ? EGifPutScreenDesc(gif_, width, height, 8, 0, map) : GIF_ERROR;
  GifFreeMapObject(map);
  if (ok == GIF_ERROR) Fail("write", gif_->Error);
  // NETSCAPE2.0 application extension: loop forever.
  static const GifByteType kLoop[3] = {1, 0, 0};
  if (EGifPutExtensionLeader(gif_, APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
      EGifPutExtensionBlock(gif_, 11, "NETSCAPE2.0") == GIF_ERROR ||
      EGifPutExtensionBlock(gif_, 3, kLoop) == GIF_ERROR || EGifPutExtensionTrailer(gif_) == GIF_ERROR) {
    Fail("write", gif_->Error);
  }
  indices_.resize(static_cast<size_t>(width) * height);
}

GifWriter::~GifWriter() {
  if (gif_) {
    int error = 0;
    EGifCloseFile(gif_, &error);
  }
  // out_ goes without Commit(): its temp file is removed and the target keeps what it had.
}

int GifWriter::Output(GifFileType* gif, const uint8_t* bytes, int length) {
  auto* self = static_cast<GifWriter*>(gif->UserData);
  if (!self->write_error_.empty()) return 0;
  self->buffer_.append(reinterpret_cast<const char*>(bytes), static_cast<size_t>(length));
  if (self->buffer_.size() >= (size_t{1} << 16)) {
    try {
      self->Flush();
    } catch (const nn::FileWriteError& e) {  // giflib is C: nothing may be thrown through it
      self->write_error_ = e.what();
      return 0;
    }
  }
  return length;
}

void GifWriter::Flush() {
  out_->Write(std::string_view(buffer_));
  buffer_.clear();
}

uint8_t GifWriter::Nearest(uint32_t rgb) {
  if (auto it = nearest_.find(rgb); it != nearest_.end()) return it->second;
  const int r = rgb >> 16, g = (rgb >> 8) & 255, b = rgb & 255;
  const std::vector<uint8_t>& p = Palette();
  int best = 0, best_d = std::numeric_limits<int>::max();
  for (int i = 0; i < kPaletteSize; ++i) {
    const int dr = r - p[3 * i], dg = g - p[3 * i + 1], db = b - p[3 * i + 2];
    const int d = 3 * dr * dr + 4 * dg * dg + 2 * db * db;  // rough perceptual weights
    if (d < best_d) best = i, best_d = d;
  }
  nearest_.emplace(rgb, static_cast<uint8_t>(best));
  return static_cast<uint8_t>(best);
}

void GifWriter::AddFrame(const engine::Image& frame, int delay_cs) {
  if (!gif_) throw GifError(fmt::format("cannot write GIF '{}': already closed", path_));
  if (frame.width != width_ || frame.height != height_) {
    throw std::invalid_argument(fmt::format("GIF frame must be {}x{} (got {}x{})", width_, height_, frame.width,
                                            frame.height));
  }
  if (delay_cs < 1 || delay_cs > 65535) {
    throw std::invalid_argument(fmt::format("GIF frame delay must be in [1, 65535] cs (got {})", delay_cs));
  }
  for (size_t i = 0; i < indices_.size(); ++i) {
    const uint8_t* px = frame.rgb.data() + 3 * i;
    indices_[i] = Nearest(static_cast<uint32_t>(px[0]) << 16 | static_cast<uint32_t>(px[1]) << 8 | px[2]);
  }
  GraphicsControlBlock gcb{};
  gcb.DisposalMode = DISPOSE_DO_NOT;
  gcb.UserInputFlag = false;
  gcb.DelayTime = delay_cs;
  gcb.TransparentColor = NO_TRANSPARENT_COLOR;
  GifByteType ext[4];
  const size_t len = EGifGCBToExtension(&gcb, ext);
  if (EGifPutExtension(gif_, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(len), ext) == GIF_ERROR ||
      EGifPutImageDesc(gif_, 0, 0, width_, height_, false, nullptr) == GIF_ERROR) {
    Fail("write", gif_->Error);
  }
  for (int y = 0; y < height_; ++y) {
    if (EGifPutLine(gif_, indices_.data() + static_cast<size_t>(y) * width_, width_) == GIF_ERROR) {
      Fail("write", gif_->Error);
    }
  }
  ++frames_;
}

void GifWriter::Close() {
  if (!gif_) return;
  int error = 0;
  GifFileType* gif = gif_;
  gif_ = nullptr;
  if (EGifCloseFile(gif, &error) == GIF_ERROR) Fail("write", error);
  try {
    Flush();
    out_->Commit();
  } catch (const nn::FileWriteError& e) {
    throw GifError(std::string("cannot write ") + e.what());
  }
}

}  // namespace gridppo::tools
