#include "model/motion/resample.h"

#include <cmath>

#include "absl/strings/str_format.h"

namespace motionedit::motion {
namespace {

// Writes the motion at fractional frame `src` (in [0, N - 1]) into frame k of `out`.
void SampleAt(const Motion& motion, double src, int k, Motion& out) {
  const int n = motion.num_frames;
  const int i0 = static_cast<int>(std::floor(src));
  const int i1 = std::min(i0 + 1, n - 1);
  const double t = src - i0;
  for (int j = 0; j < kNumJoints; ++j) {
    if (t < 1e-12 || i0 == i1) {
      out.SetRotation(k, j, motion.Rotation(i0, j));
      continue;
    }
    const Quat q = Slerp(AxisAngleToQuat(motion.Rotation(i0, j)), AxisAngleToQuat(motion.Rotation(i1, j)), t);
    out.SetRotation(k, j, QuatToAxisAngle(q));
  }
  const Vec3 a = motion.Translation(i0), b = motion.Translation(i1);
  out.SetTranslation(k, a + (b - a) * t);
}

}  // namespace

absl::StatusOr<Motion> Resample(const Motion& motion, double target_fps) {
  if (absl::Status s = ValidateMotion(motion); !s.ok()) return s;
  if (!std::isfinite(target_fps) || target_fps <= 0)
    return absl::InvalidArgumentError(
        absl::StrFormat("target frame rate must be > 0, got %g", target_fps));
  if (std::abs(target_fps - motion.fps) < 1e-9) return motion;
  const int n = motion.num_frames;
  const double duration = (n - 1) / motion.fps;
  // A small epsilon keeps an exact multiple (e.g. 120 -> 30 fps) from losing the last frame.
  const int out_n = static_cast<int>(std::floor(duration * target_fps + 1e-6)) + 1;
  Motion out = Motion::Zeros(out_n, target_fps);
  for (int k = 0; k < out_n; ++k) SampleAt(motion, std::min(k * motion.fps / target_fps, n - 1.0), k, out);
  return out;
}

absl::StatusOr<Motion> Retime(const Motion& motion, int num_frames) {
  if (absl::Status s = ValidateMotion(motion); !s.ok()) return s;
  if (num_frames < 1 || num_frames > 100000)
    return absl::InvalidArgumentError(absl::StrFormat("retime: frame count %d is out of range [1, 100000]", num_frames));
  if (num_frames == motion.num_frames) return motion;
  Motion out = Motion::Zeros(num_frames, motion.fps);
  const double step = num_frames > 1 ? (motion.num_frames - 1.0) / (num_frames - 1.0) : 0.0;
  for (int k = 0; k < num_frames; ++k) SampleAt(motion, std::min(k * step, motion.num_frames - 1.0), k, out);
  return out;
}

absl::StatusOr<Features> RetimeFeatures(const Features& features, int num_frames, const Skeleton& skeleton) {
  if (num_frames == features.num_frames) return features;
  auto decoded = DecodeFeatures(features);
  if (!decoded.ok()) return decoded.status();
  auto retimed = Retime(*decoded, num_frames);
  if (!retimed.ok()) return retimed.status();
  return EncodeFeatures(*retimed, skeleton);
}

}  // namespace motionedit::motion
