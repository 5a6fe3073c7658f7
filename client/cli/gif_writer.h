// Animated GIF output through giflib: a GIF89a file with one global 256-colour
// palette, frames of the screen's size with their own display times, looping
// forever; and PaletteQuantizer, which maps RGB pixels to that palette.
//
// GifWriter and PaletteQuantizer own their state and are not thread-safe: use
// each from one thread at a time (distinct instances are independent).
#ifndef MOTIONEDIT_CLIENT_CLI_GIF_WRITER_H_
#define MOTIONEDIT_CLIENT_CLI_GIF_WRITER_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace motionedit::cli {

inline constexpr int kGifPaletteSize = 256;

struct Rgb8 {
  uint8_t r = 0, g = 0, b = 0;
};
using GifPalette = std::array<Rgb8, kGifPaletteSize>;

// Maps 0xRRGGBB pixels to the nearest palette entry (squared RGB distance),
// remembering each colour it has seen: drawings have few distinct colours.
class PaletteQuantizer {
 public:
  explicit PaletteQuantizer(const GifPalette& palette) : palette_(palette) {}

  uint8_t Index(uint32_t rgb);

 private:
  GifPalette palette_;
  std::unordered_map<uint32_t, uint8_t> cache_;
};

class GifWriter {
 public:
  // Creates (truncates) `path` and writes the header, the palette and the
  // loop extension. Errors name the path. Width and height are in 1..65535.
  static absl::StatusOr<std::unique_ptr<GifWriter>> Create(const std::string& path, int width,
                                                           int height, const GifPalette& palette);
  // Closes the file if Close was not called; a file not closed by Close is
  // removed, as it is incomplete.
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  // Appends a full-screen frame: width * height palette indices, row-major,
  // shown for `delay_cs` hundredths of a second (0..65535).
  absl::Status AddFrame(const std::vector<uint8_t>& indices, int delay_cs);
  // Writes the trailer and closes the file.
  absl::Status Close();

  int frames_written() const { return frames_written_; }

 private:
  struct State;  // giflib's handle, kept out of this header
  GifWriter(std::string path, int width, int height, std::unique_ptr<State> state);
  absl::Status GifError(const char* what, int code) const;

  std::string path_;
  int width_, height_;
  int frames_written_ = 0;
  std::unique_ptr<State> state_;
};

}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_GIF_WRITER_H_
