#include "client/cli/render_command.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_format.h"
#include "client/cli/cli_flags.h"
#include "client/cli/motion_render.h"
#include "client/cli/stick_figure.h"
#include "model/motion/motion_file.h"
#include "model/motion/skeleton.h"

namespace motionedit::cli {
namespace {

using motion::LoadedMotion;
using motion::Skeleton;

constexpr char kUsage[] =
    "usage: motionedit render IN [IN2] --out FILE.png|FILE.gif [--frames K] [--fps F]\n"
    "                         [--view side|front|top] [--width W] [--height H]\n"
    "\n"
    "Draws stick figures of the motion IN, or of a source IN (grey-blue) and an\n"
    "edited motion IN2 (orange) overlaid in the same panels; motions of\n"
    "different lengths are matched by normalised time. Inputs are any file\n"
    "`motionedit convert` reads (.npz, .npy, .bvh). One fixed camera is fitted\n"
    "to every frame of every input. The output follows the extension of --out:\n"
    "  .png  a filmstrip of K evenly spaced frames side by side (K*W x H pixels)\n"
    "  .gif  a looping animation of W x H frames, at most F frames per second\n"
    "\n"
    "Flags:\n"
    "  --out FILE        the picture to write (required)\n"
    "  --frames K        panels of a .png filmstrip, 1..256 (default 8)\n"
    "  --fps F           most frames per second of a .gif, (0, 50] (default 15)\n"
    "  --view V          side (from the subject's right), front, or top (default side)\n"
    "  --width W         width of a panel or GIF frame in pixels, 16..4096 (default 200)\n"
    "  --height H        height of a panel or GIF frame in pixels, 16..4096 (default 300)\n"
    "  --skeleton FILE   skeleton JSON for the joint positions; default: a BVH\n"
    "                    input's own skeleton, otherwise the bundled default\n"
    "  --features-fps F  frame rate of a .npy features input (default 30)\n";

enum class OutputKind { kPng, kGif };

// The lower-case extension of `path` ("" when it has none).
std::string Extension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return absl::AsciiStrToLower(path.substr(dot));
}

// An integer flag's value in [lo, hi]; InvalidArgument naming the flag.
absl::Status IntFlag(const char* name, int64_t value, int lo, int hi, int* out) {
  if (!(value >= lo && value <= hi))
    return absl::InvalidArgumentError(
        absl::StrFormat("--%s must be an integer in %d..%d, got %d", name, lo, hi, value));
  *out = static_cast<int>(value);
  return absl::OkStatus();
}

constexpr absl::string_view kRenderFlags[] = {"out", "frames", "fps", "view", "width", "height", "skeleton",
                                              "features_fps"};

int Run(const std::vector<std::string>& args) {
  ParsedArgs parsed;
  if (absl::Status s = ParseFlags("render", {kRenderFlags}, args, &parsed); !s.ok())
    return UsageError(std::string(s.message()));
  if (parsed.help) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  const std::vector<std::string>& inputs = parsed.positional;
  const bool out_set = parsed.Given("out"), frames_set = parsed.Given("frames"), fps_set = parsed.Given("fps");
  const std::string out_path = absl::GetFlag(FLAGS_out), view_name = absl::GetFlag(FLAGS_view);
  const std::string skeleton_path = absl::GetFlag(FLAGS_skeleton);
  const int64_t frames_flag = absl::GetFlag(FLAGS_frames), width_flag = absl::GetFlag(FLAGS_width),
                height_flag = absl::GetFlag(FLAGS_height);
  const double fps = fps_set ? absl::GetFlag(FLAGS_fps) : 15, features_fps = absl::GetFlag(FLAGS_features_fps);
  if (inputs.empty() || inputs.size() > 2)
    return UsageError(absl::StrFormat(
        "render needs one or two input files, got %d (usage: motionedit render IN [IN2] --out "
        "FILE.png|FILE.gif)",
        inputs.size()));
  if (!out_set || out_path.empty())
    return UsageError("render needs --out FILE.png or --out FILE.gif");
  const std::string extension = Extension(out_path);
  OutputKind kind;
  if (extension == ".png") {
    kind = OutputKind::kPng;
  } else if (extension == ".gif") {
    kind = OutputKind::kGif;
  } else if (extension.empty()) {
    return UsageError(
        absl::StrFormat("--out '%s' has no extension (expected .png or .gif)", out_path));
  } else {
    return UsageError(absl::StrFormat(
        "unsupported output extension '%s' for --out (expected .png or .gif)", extension));
  }
  if (kind == OutputKind::kPng && fps_set) return UsageError("--fps applies to .gif output only");
  if (kind == OutputKind::kGif && frames_set)
    return UsageError("--frames applies to .png output only (a .gif shows every frame, see --fps)");
  int frames = 0, width = 0, height = 0;
  for (const absl::Status& s :
       {IntFlag("frames", frames_flag, 1, kMaxFilmstripFrames, &frames),
        IntFlag("width", width_flag, kMinPanelSize, kMaxPanelSize, &width),
        IntFlag("height", height_flag, kMinPanelSize, kMaxPanelSize, &height)})
    if (!s.ok()) return UsageError(std::string(s.message()));
  if (kind == OutputKind::kPng && static_cast<long long>(frames) * width > kMaxImageWidth)
    return UsageError(absl::StrFormat(
        "--frames %d x --width %d is wider than %d pixels; use fewer or narrower panels", frames,
        width, kMaxImageWidth));
  if (!(fps > 0 && fps <= kMaxGifFps))
    return UsageError(absl::StrFormat("--fps must be in (0, %g], got %g", kMaxGifFps, fps));
  if (!(features_fps > 0))
    return UsageError(absl::StrFormat("--features-fps must be > 0, got %g", features_fps));
  absl::StatusOr<View> view = ParseView(view_name);
  if (!view.ok()) return UsageError("--view: " + std::string(view.status().message()));
  for (const std::string& in : inputs)
    if (absl::StatusOr<motion::MotionFormat> f = motion::MotionFormatFromPath(in); !f.ok())
      return UsageError(std::string(f.status().message()));

  std::optional<Skeleton> skeleton;
  if (!skeleton_path.empty()) {
    absl::StatusOr<Skeleton> s = Skeleton::Load(skeleton_path);
    if (!s.ok()) return Failure(s.status());
    skeleton = *std::move(s);
  }
  motion::ReadOptions read_options;
  read_options.features_fps = features_fps;
  std::vector<JointTrack> tracks;
  for (const std::string& in : inputs) {
    absl::StatusOr<LoadedMotion> loaded = motion::LoadMotionFile(in, read_options);
    if (!loaded.ok()) return Failure(loaded.status());
    const Skeleton& bones =
        skeleton ? *skeleton : (loaded->skeleton ? *loaded->skeleton : Skeleton::Default());
    absl::StatusOr<JointTrack> track = JointTrackFromMotion(bones, loaded->motion);
    if (!track.ok()) return Failure(absl::StrFormat("%s: %s", in, track.status().message()));
    tracks.push_back(*std::move(track));
  }
  std::vector<RenderLayer> layers;
  for (size_t i = 0; i < tracks.size(); ++i)
    layers.push_back({&tracks[i], i == 0 ? kSourceColour : kEditedColour});

  if (kind == OutputKind::kPng) {
    FilmstripOptions options;
    options.view = *view;
    options.frames = frames;
    options.panel_width = width;
    options.panel_height = height;
    if (absl::Status s = WriteFilmstripPng(out_path, layers, options); !s.ok()) return Failure(s);
    std::printf("wrote %s (filmstrip of %d frames, %dx%d, %s view)\n", out_path.c_str(), frames,
                frames * width, height, view_name.c_str());
  } else {
    AnimationOptions options;
    options.view = *view;
    options.max_fps = fps;
    options.width = width;
    options.height = height;
    absl::StatusOr<int> written = WriteAnimationGif(out_path, layers, options);
    if (!written.ok()) return Failure(written.status());
    std::printf("wrote %s (animation of %d frames, %dx%d, %s view)\n", out_path.c_str(), *written,
                width, height, view_name.c_str());
  }
  return kExitOk;
}

}  // namespace

const Command& RenderCommand() {
  static const Command kCommand{
      "render", "draw stick figures of a motion, or a source and an edit, as .png or .gif", kUsage,
      &Run};
  return kCommand;
}

}  // namespace motionedit::cli
