// Episode animations: RGB8 frames -> fixed 256-colour palette (nearest colour, memoized per distinct colour) ->
// giflib (LZW) -> 64 KiB chunks -> nn::AtomicFileWriter -> one looping GIF89a, each frame with its own delay. The file
// appears whole at Close(); until then (and for ever, if the writer is destroyed first: an error, an interrupt) the
// file that was there is untouched.
//
// Example:
//   gridppo::tools::GifWriter gif("episode.gif", frame.width, frame.height);
//   gif.AddFrame(frame, /*delay_cs=*/20);
//   gif.Close();  // throws on a write error; the destructor discards the unfinished file
//
// The palette holds the scene's exact colours (Minigrid tiles, their highlighted variants, caption colours), the
// anti-aliasing blends between the colours that meet at edges, a 5x5x5 colour cube and a grey ramp, so frames of
// the grid quantize without visible error and the encoding does not depend on the frame content.
// Threading: one thread per writer.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/render.h"
#include "nn/atomic_file.h"

struct GifFileType;

namespace gridppo::tools {

// A GIF could not be created or written; the message names the file and the reason (giflib's, or the OS's as
// "cannot write PATH: write failed: No space left on device").
class GifError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class GifWriter {
 public:
  static constexpr int kPaletteSize = 256;
  // The palette as RGB triples (kPaletteSize of them).
  static const std::vector<uint8_t>& Palette();

  GifWriter(const std::string& path, int width, int height);
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  // frame must be width x height; delay in hundredths of a second (GIF's unit), 1..65535.
  void AddFrame(const engine::Image& frame, int delay_cs);
  void Close();
  int frames() const { return frames_; }

 private:
  uint8_t Nearest(uint32_t rgb);
  [[noreturn]] void Fail(const char* what, int error);
  // giflib's output callback: bytes -> buffer_ -> out_ in chunks; a failure is kept in write_error_ for Fail.
  static int Output(GifFileType* gif, const uint8_t* bytes, int length);
  void Flush();

  std::string path_;
  int width_, height_;
  std::unique_ptr<nn::AtomicFileWriter> out_;
  std::string buffer_;
  std::string write_error_;
  GifFileType* gif_ = nullptr;
  int frames_ = 0;
  std::vector<uint8_t> indices_;
  std::unordered_map<uint32_t, uint8_t> nearest_;
};

}  // namespace gridppo::tools
