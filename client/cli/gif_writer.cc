#include "client/cli/gif_writer.h"

#include <fcntl.h>
#include <gif_lib.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <utility>

#include "absl/strings/str_format.h"

namespace motionedit::cli {

uint8_t PaletteQuantizer::Index(uint32_t rgb) {
  if (auto it = cache_.find(rgb); it != cache_.end()) return it->second;
  const int r = (rgb >> 16) & 0xff, g = (rgb >> 8) & 0xff, b = rgb & 0xff;
  int best = 0;
  int best_distance = std::numeric_limits<int>::max();
  for (int i = 0; i < kGifPaletteSize; ++i) {
    const int dr = r - palette_[i].r, dg = g - palette_[i].g, db = b - palette_[i].b;
    const int distance = dr * dr + dg * dg + db * db;
    if (distance < best_distance) best = i, best_distance = distance;
  }
  cache_.emplace(rgb, static_cast<uint8_t>(best));
  return static_cast<uint8_t>(best);
}

struct GifWriter::State {
  GifFileType* gif = nullptr;  // owned; null once closed
};

GifWriter::GifWriter(std::string path, int width, int height, std::unique_ptr<State> state)
    : path_(std::move(path)), width_(width), height_(height), state_(std::move(state)) {}

GifWriter::~GifWriter() {
  if (state_->gif == nullptr) return;
  int error = 0;
  EGifCloseFile(state_->gif, &error);
  state_->gif = nullptr;
  std::remove(path_.c_str());
}

absl::Status GifWriter::GifError(const char* what, int code) const {
  const char* detail = GifErrorString(code);
  return absl::InternalError(absl::StrFormat("cannot write %s: %s failed (%s)", path_, what,
                                             detail != nullptr ? detail : "unknown giflib error"));
}

absl::StatusOr<std::unique_ptr<GifWriter>> GifWriter::Create(const std::string& path, int width,
                                                             int height,
                                                             const GifPalette& palette) {
  if (width < 1 || width > 65535 || height < 1 || height > 65535)
    return absl::InvalidArgumentError(
        absl::StrFormat("GIF size must be 1..65535 pixels a side, got %dx%d", width, height));
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0)
    return absl::NotFoundError(absl::StrFormat("cannot write %s: %s", path, std::strerror(errno)));
  int error = 0;
  auto state = std::make_unique<State>();
  state->gif = EGifOpenFileHandle(fd, &error);
  if (state->gif == nullptr) {
    close(fd);
    std::remove(path.c_str());
    return absl::InternalError(absl::StrFormat("cannot write %s: %s", path, GifErrorString(error)));
  }
  // From here on the writer owns the handle (and removes the file on failure).
  std::unique_ptr<GifWriter> writer(new GifWriter(path, width, height, std::move(state)));
  GifFileType* gif = writer->state_->gif;
  EGifSetGifVersion(gif, /*gif89=*/true);

  GifColorType colours[kGifPaletteSize];
  for (int i = 0; i < kGifPaletteSize; ++i) colours[i] = {palette[i].r, palette[i].g, palette[i].b};
  ColorMapObject* map = GifMakeMapObject(kGifPaletteSize, colours);
  if (map == nullptr) return absl::ResourceExhaustedError("out of memory for the GIF palette");
  const int put = EGifPutScreenDesc(gif, width, height, /*ColorRes=*/8, /*BackGround=*/0, map);
  GifFreeMapObject(map);  // EGifPutScreenDesc keeps its own copy
  if (put == GIF_ERROR) return writer->GifError("writing the screen descriptor", gif->Error);

  // NETSCAPE2.0 application extension: loop forever.
  static const char kNetscape[] = "NETSCAPE2.0";
  const unsigned char loop[3] = {1, 0, 0};  // sub-block 1, loop count 0 (little-endian)
  if (EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
      EGifPutExtensionBlock(gif, 11, kNetscape) == GIF_ERROR ||
      EGifPutExtensionBlock(gif, 3, loop) == GIF_ERROR || EGifPutExtensionTrailer(gif) == GIF_ERROR)
    return writer->GifError("writing the loop extension", gif->Error);
  return writer;
}

absl::Status GifWriter::AddFrame(const std::vector<uint8_t>& indices, int delay_cs) {
  if (state_->gif == nullptr) return absl::FailedPreconditionError("GIF writer is closed");
  if (indices.size() != static_cast<size_t>(width_) * height_)
    return absl::InvalidArgumentError(absl::StrFormat("GIF frame has %d pixels, expected %dx%d",
                                                      indices.size(), width_, height_));
  if (delay_cs < 0 || delay_cs > 65535)
    return absl::InvalidArgumentError(absl::StrFormat("GIF frame delay %d out of range", delay_cs));
  GifFileType* gif = state_->gif;
  GraphicsControlBlock control;
  control.DisposalMode = DISPOSE_DO_NOT;
  control.UserInputFlag = false;
  control.DelayTime = delay_cs;
  control.TransparentColor = NO_TRANSPARENT_COLOR;
  GifByteType extension[4];
  const size_t extension_size = EGifGCBToExtension(&control, extension);
  if (EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(extension_size), extension) ==
      GIF_ERROR)
    return GifError("writing a frame's control block", gif->Error);
  if (EGifPutImageDesc(gif, 0, 0, width_, height_, /*GifInterlace=*/false, nullptr) == GIF_ERROR)
    return GifError("writing a frame's image descriptor", gif->Error);
  // giflib masks the pixels of the line in place, so it gets a copy.
  std::vector<GifPixelType> pixels(indices.begin(), indices.end());
  for (int y = 0; y < height_; ++y)
    if (EGifPutLine(gif, &pixels[static_cast<size_t>(y) * width_], width_) == GIF_ERROR)
      return GifError("writing a frame's pixels", gif->Error);
  ++frames_written_;
  return absl::OkStatus();
}

absl::Status GifWriter::Close() {
  if (state_->gif == nullptr) return absl::FailedPreconditionError("GIF writer is closed");
  int error = 0;
  const int result = EGifCloseFile(state_->gif, &error);  // frees the handle either way
  state_->gif = nullptr;
  if (result == GIF_ERROR) {
    std::remove(path_.c_str());
    return GifError("finishing the file", error);
  }
  return absl::OkStatus();
}

}  // namespace motionedit::cli
