// Pictures of one or more motions overlaid, each in its colour, through one
// fixed camera (stick_figure.h) fitted to all of them:
//   - a filmstrip PNG: K panels side by side at evenly spaced normalised times;
//   - an animated GIF: the frames of the longest motion, subsampled to at most
//     a frame rate, the others shown at the same normalised time.
// Later layers are drawn over earlier ones. Pure functions of their arguments
// that write only the named file; thread-safe.
#ifndef MOTIONEDIT_CLIENT_CLI_MOTION_RENDER_H_
#define MOTIONEDIT_CLIENT_CLI_MOTION_RENDER_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/cli/stick_figure.h"

namespace motionedit::cli {

// Grey-blue and orange: the source and the edited motion.
inline constexpr Rgb kSourceColour{0.29, 0.42, 0.62};
inline constexpr Rgb kEditedColour{0.96, 0.50, 0.09};

// One motion to draw. The track is borrowed for the duration of the call.
struct RenderLayer {
  const JointTrack* track = nullptr;
  Rgb colour;
};

// Limits of the picture sizes the renderers accept.
inline constexpr int kMinPanelSize = 16;
inline constexpr int kMaxPanelSize = 4096;
inline constexpr int kMaxImageWidth = 32767;  // Cairo's image surface limit
inline constexpr int kMaxFilmstripFrames = 256;
inline constexpr double kMaxGifFps = 50;  // GIF delays are in 1/100 s; viewers slow below 2

struct FilmstripOptions {
  View view = View::kSide;
  int frames = 8;  // panels, 1..kMaxFilmstripFrames
  int panel_width = 200, panel_height = 300;
};

// Writes a (frames * panel_width) x panel_height PNG; panel k shows normalised
// time k / (frames - 1) (0 for a single panel). InvalidArgument for options
// out of range or no layers; errors writing the file name the path.
absl::Status WriteFilmstripPng(const std::string& path, const std::vector<RenderLayer>& layers,
                               const FilmstripOptions& options);

struct AnimationOptions {
  View view = View::kSide;
  double max_fps = 15;  // (0, kMaxGifFps]
  int width = 200, height = 300;
};

// The frames of an animation: which normalised time each shows and for how
// long, in hundredths of a second.
struct AnimationTimeline {
  std::vector<double> times;
  std::vector<int> delays_cs;
};

// The reference is the layer of the longest duration ((frames - 1) / fps; the
// first of equals): every `step`-th of its frames, step = ceil(fps / max_fps),
// with delays rounded so that their sum keeps the motion's real time.
AnimationTimeline MakeAnimationTimeline(const std::vector<RenderLayer>& layers, double max_fps);

// Writes a looping GIF89a of width x height frames along MakeAnimationTimeline;
// returns the number of frames. Errors as for WriteFilmstripPng.
absl::StatusOr<int> WriteAnimationGif(const std::string& path,
                                      const std::vector<RenderLayer>& layers,
                                      const AnimationOptions& options);

}  // namespace motionedit::cli

#endif  // MOTIONEDIT_CLIENT_CLI_MOTION_RENDER_H_
