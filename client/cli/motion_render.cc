#include "client/cli/motion_render.h"

#include <cairo.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>

#include "absl/strings/str_format.h"
#include "client/cli/gif_writer.h"

namespace motionedit::cli {
namespace {

constexpr Rgb kPanelSeparator{0.85, 0.85, 0.85};

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* cr) const { cairo_destroy(cr); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using Context = std::unique_ptr<cairo_t, ContextDeleter>;

absl::Status CheckLayers(const std::vector<RenderLayer>& layers) {
  if (layers.empty()) return absl::InvalidArgumentError("nothing to render: no motions");
  for (const RenderLayer& layer : layers)
    if (layer.track == nullptr || layer.track->num_frames() == 0)
      return absl::InvalidArgumentError("nothing to render: a motion has no frames");
  return absl::OkStatus();
}

absl::Status CheckPanelSize(int width, int height) {
  if (width < kMinPanelSize || width > kMaxPanelSize || height < kMinPanelSize ||
      height > kMaxPanelSize)
    return absl::InvalidArgumentError(absl::StrFormat("panel size must be %d..%d pixels, got %dx%d",
                                                      kMinPanelSize, kMaxPanelSize, width, height));
  return absl::OkStatus();
}

PanelCamera FitCamera(View view, const std::vector<RenderLayer>& layers, int width, int height) {
  std::vector<const JointTrack*> tracks;
  for (const RenderLayer& layer : layers) tracks.push_back(layer.track);
  return PanelCamera::Fit(view, tracks, width, height);
}

// Draws every layer at normalised time t into the panel at the current origin.
void DrawPanel(cairo_t* cr, const PanelCamera& camera, const std::vector<RenderLayer>& layers,
               double t) {
  cairo_save(cr);
  cairo_rectangle(cr, 0, 0, camera.width(), camera.height());
  cairo_clip(cr);
  DrawPanelBackground(cr, camera);
  for (const RenderLayer& layer : layers)
    DrawStickFigure(cr, camera, layer.track->AtNormalizedTime(t),
                    DefaultFigureStyle(camera, layer.colour));
  cairo_restore(cr);
}

cairo_status_t WriteToFile(void* closure, const unsigned char* data, unsigned int length) {
  return std::fwrite(data, 1, length, static_cast<std::FILE*>(closure)) == length
             ? CAIRO_STATUS_SUCCESS
             : CAIRO_STATUS_WRITE_ERROR;
}

absl::Status WritePng(cairo_surface_t* surface, const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr)
    return absl::NotFoundError(absl::StrFormat("cannot write %s: %s", path, std::strerror(errno)));
  const cairo_status_t status = cairo_surface_write_to_png_stream(surface, &WriteToFile, file);
  const int saved_errno = errno;
  const bool closed = std::fclose(file) == 0;
  if (status != CAIRO_STATUS_SUCCESS || !closed) {
    std::remove(path.c_str());
    return absl::DataLossError(absl::StrFormat("cannot write %s: %s", path,
                                               status == CAIRO_STATUS_WRITE_ERROR || !closed
                                                   ? std::strerror(saved_errno)
                                                   : cairo_status_to_string(status)));
  }
  return absl::OkStatus();
}

Rgb8 ToRgb8(const Rgb& c) {
  auto byte = [](double v) {
    return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255));
  };
  return {byte(c.r), byte(c.g), byte(c.b)};
}

// White, then for the ground line and each layer's colour a ramp of blends
// from white to that colour: what antialiased drawing on white produces.
GifPalette MakePalette(const std::vector<RenderLayer>& layers) {
  std::vector<Rgb> inks = {kGroundLine};
  for (const RenderLayer& layer : layers) inks.push_back(layer.colour);
  GifPalette palette;
  palette.fill(ToRgb8(kPanelBackground));
  const int levels = std::max<int>(1, (kGifPaletteSize - 1) / static_cast<int>(inks.size()));
  int next = 1;
  for (const Rgb& ink : inks)
    for (int level = 1; level <= levels && next < kGifPaletteSize; ++level) {
      const double a = static_cast<double>(level) / levels;
      const Rgb& w = kPanelBackground;
      palette[next++] =
          ToRgb8({w.r + a * (ink.r - w.r), w.g + a * (ink.g - w.g), w.b + a * (ink.b - w.b)});
    }
  return palette;
}

}  // namespace

absl::Status WriteFilmstripPng(const std::string& path, const std::vector<RenderLayer>& layers,
                               const FilmstripOptions& options) {
  if (absl::Status s = CheckLayers(layers); !s.ok()) return s;
  if (absl::Status s = CheckPanelSize(options.panel_width, options.panel_height); !s.ok()) return s;
  if (options.frames < 1 || options.frames > kMaxFilmstripFrames)
    return absl::InvalidArgumentError(
        absl::StrFormat("frames must be 1..%d, got %d", kMaxFilmstripFrames, options.frames));
  if (static_cast<int64_t>(options.frames) * options.panel_width > kMaxImageWidth)
    return absl::InvalidArgumentError(
        absl::StrFormat("filmstrip too wide: %d frames x %d pixels > %d", options.frames,
                        options.panel_width, kMaxImageWidth));
  const PanelCamera camera =
      FitCamera(options.view, layers, options.panel_width, options.panel_height);
  Surface surface(cairo_image_surface_create(
      CAIRO_FORMAT_RGB24, options.frames * options.panel_width, options.panel_height));
  Context cr(cairo_create(surface.get()));
  if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
    return absl::ResourceExhaustedError(
        absl::StrFormat("cannot create a %dx%d image: %s", options.frames * options.panel_width,
                        options.panel_height, cairo_status_to_string(cairo_status(cr.get()))));
  for (int k = 0; k < options.frames; ++k) {
    const double t = options.frames > 1 ? static_cast<double>(k) / (options.frames - 1) : 0.0;
    cairo_save(cr.get());
    cairo_translate(cr.get(), static_cast<double>(k) * options.panel_width, 0);
    DrawPanel(cr.get(), camera, layers, t);
    cairo_restore(cr.get());
  }
  cairo_set_source_rgb(cr.get(), kPanelSeparator.r, kPanelSeparator.g, kPanelSeparator.b);
  cairo_set_line_width(cr.get(), 1);
  for (int k = 1; k < options.frames; ++k) {
    const double x = static_cast<double>(k) * options.panel_width + 0.5;  // one crisp column
    cairo_move_to(cr.get(), x, 0);
    cairo_line_to(cr.get(), x, options.panel_height);
  }
  cairo_stroke(cr.get());
  cairo_surface_flush(surface.get());
  return WritePng(surface.get(), path);
}

AnimationTimeline MakeAnimationTimeline(const std::vector<RenderLayer>& layers, double max_fps) {
  AnimationTimeline timeline;
  const JointTrack* reference = nullptr;
  double longest = -1;
  for (const RenderLayer& layer : layers) {
    const double duration = (layer.track->num_frames() - 1) / layer.track->fps;
    if (duration > longest) reference = layer.track, longest = duration;
  }
  if (reference == nullptr || !(max_fps > 0)) return timeline;
  const int n = reference->num_frames();
  const double fps = reference->fps;
  const int step = std::max(1, static_cast<int>(std::ceil(fps / max_fps - 1e-9)));
  auto centiseconds = [&](int frame) { return std::llround(100.0 * frame / fps); };
  for (int i = 0; i < n; i += step) {
    timeline.times.push_back(n > 1 ? static_cast<double>(i) / (n - 1) : 0.0);
    const long long delay = centiseconds(i + step) - centiseconds(i);
    timeline.delays_cs.push_back(static_cast<int>(std::clamp<long long>(delay, 1, 65535)));
  }
  return timeline;
}

absl::StatusOr<int> WriteAnimationGif(const std::string& path,
                                      const std::vector<RenderLayer>& layers,
                                      const AnimationOptions& options) {
  if (absl::Status s = CheckLayers(layers); !s.ok()) return s;
  if (absl::Status s = CheckPanelSize(options.width, options.height); !s.ok()) return s;
  if (!(options.max_fps > 0 && options.max_fps <= kMaxGifFps))
    return absl::InvalidArgumentError(
        absl::StrFormat("GIF frame rate must be in (0, %g], got %g", kMaxGifFps, options.max_fps));
  const PanelCamera camera = FitCamera(options.view, layers, options.width, options.height);
  const AnimationTimeline timeline = MakeAnimationTimeline(layers, options.max_fps);

  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, options.width, options.height));
  Context cr(cairo_create(surface.get()));
  if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
    return absl::ResourceExhaustedError(
        absl::StrFormat("cannot create a %dx%d image: %s", options.width, options.height,
                        cairo_status_to_string(cairo_status(cr.get()))));
  const GifPalette palette = MakePalette(layers);
  absl::StatusOr<std::unique_ptr<GifWriter>> writer =
      GifWriter::Create(path, options.width, options.height, palette);
  if (!writer.ok()) return writer.status();

  PaletteQuantizer quantizer(palette);
  std::vector<uint8_t> indices(static_cast<size_t>(options.width) * options.height);
  for (size_t f = 0; f < timeline.times.size(); ++f) {
    DrawPanel(cr.get(), camera, layers, timeline.times[f]);
    cairo_surface_flush(surface.get());
    const unsigned char* data = cairo_image_surface_get_data(surface.get());
    const int stride = cairo_image_surface_get_stride(surface.get());
    for (int y = 0; y < options.height; ++y) {
      const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride);
      for (int x = 0; x < options.width; ++x)
        indices[static_cast<size_t>(y) * options.width + x] = quantizer.Index(row[x] & 0xffffff);
    }
    if (absl::Status s = (*writer)->AddFrame(indices, timeline.delays_cs[f]); !s.ok()) return s;
  }
  if (absl::Status s = (*writer)->Close(); !s.ok()) return s;
  return static_cast<int>(timeline.times.size());
}

}  // namespace motionedit::cli
