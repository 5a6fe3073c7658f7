#include "client/cli/convert_command.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "client/cli/cli_flags.h"
#include "model/motion/motion_file.h"
#include "model/motion/resample.h"
#include "model/motion/skeleton.h"

namespace motionedit::cli {
namespace {

using motion::LoadedMotion;
using motion::Motion;
using motion::MotionFormat;
using motion::Skeleton;

constexpr char kUsage[] =
    "usage: motionedit convert IN OUT [--fps F] [--skeleton FILE] [--features-fps F] [--joint_map FILE]\n"
    "\n"
    "Converts a motion file; the formats follow the extensions:\n"
    "  .npz  AMASS-style archive (poses, trans, mocap_framerate); written with\n"
    "        `joints`, the world joint positions (N x 22 x 3)\n"
    "  .npy  N x 207 motion features (MotionFix/TMED layout); read at the\n"
    "        default placement (heading 0, origin)\n"
    "  .bvh  BVH with SMPL joint names, metres, y-up (Blender: import at scale 1);\n"
    "        reading also takes BVH of other humanoid rigs (Mixamo, CMU, Unity\n"
    "        Humanoid names, or --joint_map), retargeted onto our skeleton\n"
    "\n"
    "Flags:\n"
    "  --fps F           resample to F frames per second before writing (slerp)\n"
    "  --skeleton FILE   skeleton JSON (docs/formats.md) for joint positions,\n"
    "                    features and BVH offsets; default: a BVH input's own\n"
    "                    skeleton, otherwise the bundled default skeleton\n"
    "  --features-fps F  frame rate of a .npy features input (default 30)\n"
    "  --compress        write .npz members deflated (np.savez_compressed)\n"
    "  --joint_map FILE  JSON {\"<smpl joint>\": \"<rig joint>\"} for a BVH rig whose\n"
    "                    names are not recognised (docs/formats.md)\n";

constexpr absl::string_view kConvertFlags[] = {"joint_map", "fps", "features_fps", "skeleton", "compress"};

int Run(const std::vector<std::string>& args) {
  ParsedArgs parsed;
  if (absl::Status s = ParseFlags("convert", {kConvertFlags}, args, &parsed); !s.ok())
    return UsageError(std::string(s.message()));
  if (parsed.help) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  const std::vector<std::string>& positional = parsed.positional;
  const bool fps_set = parsed.Given("fps");
  const double fps = fps_set ? absl::GetFlag(FLAGS_fps) : 0, features_fps = absl::GetFlag(FLAGS_features_fps);
  const bool compress = absl::GetFlag(FLAGS_compress);
  const std::string skeleton_path = absl::GetFlag(FLAGS_skeleton), joint_map = absl::GetFlag(FLAGS_joint_map);
  if (positional.size() != 2)
    return UsageError(absl::StrFormat(
        "convert needs an input and an output file, got %d argument(s) (usage: motionedit "
        "convert IN OUT [--fps F] [--skeleton FILE] [--features-fps F])",
        positional.size()));
  const std::string& in_path = positional[0];
  const std::string& out_path = positional[1];
  if (fps_set && !(fps > 0)) return UsageError(absl::StrFormat("--fps must be > 0, got %g", fps));
  if (!(features_fps > 0))
    return UsageError(absl::StrFormat("--features-fps must be > 0, got %g", features_fps));
  absl::StatusOr<MotionFormat> in_format = motion::MotionFormatFromPath(in_path);
  if (!in_format.ok()) return UsageError(std::string(in_format.status().message()));
  absl::StatusOr<MotionFormat> out_format = motion::MotionFormatFromPath(out_path);
  if (!out_format.ok()) return UsageError(std::string(out_format.status().message()));

  std::optional<Skeleton> skeleton;
  if (!skeleton_path.empty()) {
    absl::StatusOr<Skeleton> s = Skeleton::Load(skeleton_path);
    if (!s.ok()) return Failure(s.status());
    skeleton = *std::move(s);
  }
  motion::ReadOptions read_options;
  read_options.features_fps = features_fps;
  read_options.joint_map = joint_map;
  absl::StatusOr<LoadedMotion> loaded = motion::LoadMotionFile(in_path, read_options);
  if (!loaded.ok()) return Failure(loaded.status());
  if (loaded->retargeted)
    std::fprintf(stderr, "motionedit: note: retargeted a %s rig (units %s, scaled by %.4g) onto the SMPL skeleton\n",
                 loaded->retargeted->scheme.c_str(), loaded->retargeted->units.c_str(), loaded->retargeted->scale);
  if (!skeleton) skeleton = loaded->skeleton ? *loaded->skeleton : Skeleton::Default();
  Motion m = std::move(loaded->motion);

  if (fps_set && std::abs(fps - m.fps) > 1e-9 * fps) {
    absl::StatusOr<Motion> resampled = motion::Resample(m, fps);
    if (!resampled.ok()) return Failure(resampled.status());
    m = *std::move(resampled);
  }
  if (*out_format == MotionFormat::kFeaturesNpy && std::abs(m.fps - 30.0) > 1e-9)
    std::fprintf(stderr,
                 "motionedit: note: features .npy files carry no frame rate; writing %g fps "
                 "(the model expects 30: add --fps 30)\n",
                 m.fps);
  motion::WriteOptions write_options;
  write_options.compress_npz = compress;
  if (absl::Status s = motion::WriteMotionFile(out_path, m, *skeleton, write_options); !s.ok())
    return Failure(s);
  std::printf("wrote %s (%s, %d frames at %g fps)\n", out_path.c_str(),
              motion::MotionFormatName(*out_format), m.num_frames, m.fps);
  return kExitOk;
}

}  // namespace

const Command& ConvertCommand() {
  static const Command kCommand{"convert",
                                "convert a motion file between .npz (AMASS), .npy (features) and .bvh",
                                kUsage, &Run};
  return kCommand;
}

}  // namespace motionedit::cli
