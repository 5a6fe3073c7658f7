#include "model/motion/amass_npz.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "model/motion/kinematics.h"

namespace motionedit::motion {
namespace {

constexpr const char* kFrameRateKeys[] = {"mocap_framerate", "mocap_frame_rate"};

bool AllowedPoseColumns(int64_t c) { return c == 66 || c == 72 || c == 156 || c == 165; }

absl::StatusOr<double> ReadFrameRate(const io::NpzReader& npz, const AmassReadOptions& options) {
  for (const char* key : kFrameRateKeys) {
    if (!npz.Contains(key)) continue;
    absl::StatusOr<io::NpyArray> a = npz.Read(key);
    if (!a.ok()) return a.status();
    if (a->data.size() != 1)
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: '%s' must hold one number, found shape %s", npz.source(), key, a->ShapeString()));
    const double fps = a->data[0];
    if (!std::isfinite(fps) || fps <= 0)
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: '%s' is %g, expected a positive frame rate", npz.source(), key, fps));
    return fps;
  }
  if (options.default_fps > 0) return options.default_fps;
  return absl::InvalidArgumentError(absl::StrFormat(
      "%s: no frame rate: neither 'mocap_framerate' nor 'mocap_frame_rate' is present",
      npz.source()));
}

absl::StatusOr<io::NpyArray> ReadRequired(const io::NpzReader& npz, const char* key) {
  if (!npz.Contains(key))
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: missing key '%s' (an AMASS motion needs 'poses', 'trans' and a "
                        "frame rate)",
                        npz.source(), key));
  return npz.Read(key);
}

}  // namespace

absl::StatusOr<Motion> MotionFromAmassNpz(const io::NpzReader& npz, const AmassReadOptions& options) {
  absl::StatusOr<io::NpyArray> poses = ReadRequired(npz, "poses");
  if (!poses.ok()) return poses.status();
  absl::StatusOr<io::NpyArray> trans = ReadRequired(npz, "trans");
  if (!trans.ok()) return trans.status();
  absl::StatusOr<double> fps = ReadFrameRate(npz, options);
  if (!fps.ok()) return fps.status();

  if (poses->shape.size() != 2 || !AllowedPoseColumns(poses->shape[1]))
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: 'poses' has shape %s, expected (N, 66), (N, 72), (N, 156) or (N, 165)",
        npz.source(), poses->ShapeString()));
  if (trans->shape.size() != 2 || trans->shape[1] != 3)
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: 'trans' has shape %s, expected (N, 3)", npz.source(), trans->ShapeString()));
  const int64_t n = poses->shape[0];
  if (trans->shape[0] != n)
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: 'poses' has %d frames but 'trans' has %d", npz.source(), n, trans->shape[0]));
  if (n == 0) return absl::InvalidArgumentError(absl::StrCat(npz.source(), ": motion has zero frames"));
  if (n > std::numeric_limits<int>::max())
    return absl::InvalidArgumentError(absl::StrCat(npz.source(), ": too many frames"));

  Motion m;
  m.fps = *fps;
  m.num_frames = static_cast<int>(n);
  m.poses.resize(static_cast<size_t>(n) * kPoseDims);
  const size_t cols = static_cast<size_t>(poses->shape[1]);
  for (int64_t f = 0; f < n; ++f)
    for (int k = 0; k < kPoseDims; ++k)
      m.poses[f * kPoseDims + k] = poses->data[f * cols + k];
  m.trans = std::move(trans->data);
  if (absl::Status s = ValidateMotion(m); !s.ok())
    return absl::InvalidArgumentError(absl::StrCat(npz.source(), ": ", s.message()));
  return m;
}

absl::StatusOr<Motion> ReadAmassNpz(const std::string& path, const AmassReadOptions& options) {
  absl::StatusOr<io::NpzReader> npz = io::NpzReader::Open(path);
  if (!npz.ok()) return npz.status();
  return MotionFromAmassNpz(*npz, options);
}

absl::Status WriteAmassNpz(const std::string& path, const Motion& motion,
                           const Skeleton& skeleton, const AmassWriteOptions& options) {
  // ForwardKinematics validates the motion.
  absl::StatusOr<std::vector<double>> joints = ForwardKinematics(skeleton, motion);
  if (!joints.ok())
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", joints.status().message()));
  const int64_t n = motion.num_frames;
  std::vector<io::NpzMember> members;
  members.push_back({"poses", io::NpyArray{{n, kPoseDims}, motion.poses, "<f8"}, io::NpyDtype::kFloat64});
  members.push_back({"trans", io::NpyArray{{n, 3}, motion.trans, "<f8"}, io::NpyDtype::kFloat64});
  members.push_back({"mocap_framerate", io::NpyArray::Scalar(motion.fps), io::NpyDtype::kFloat64});
  members.push_back(
      {"joints", io::NpyArray{{n, kNumJoints, 3}, *std::move(joints), "<f8"}, io::NpyDtype::kFloat64});
  const size_t num_standard = members.size();
  for (const io::NpzMember& extra : options.extra) {
    for (size_t i = 0; i < num_standard; ++i)
      if (members[i].key == extra.key)
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s: extra array '%s' would overwrite a standard AMASS key", path, extra.key));
    members.push_back(extra);
  }
  return io::WriteNpz(path, members, options.compressed);
}

}  // namespace motionedit::motion
