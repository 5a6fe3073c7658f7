#include "model/motion/resample.h"

#include <cmath>

#include "absl/strings/str_format.h"

namespace motionedit::motion {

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
  for (int k = 0; k < out_n; ++k) {
    const double src = std::min(k * motion.fps / target_fps, static_cast<double>(n - 1));
    const int i0 = static_cast<int>(std::floor(src));
    const int i1 = std::min(i0 + 1, n - 1);
    const double t = src - i0;
    for (int j = 0; j < kNumJoints; ++j) {
      if (t < 1e-12 || i0 == i1) {
        out.SetRotation(k, j, motion.Rotation(i0, j));
        continue;
      }
      const Quat q = Slerp(AxisAngleToQuat(motion.Rotation(i0, j)),
                           AxisAngleToQuat(motion.Rotation(i1, j)), t);
      out.SetRotation(k, j, QuatToAxisAngle(q));
    }
    const Vec3 a = motion.Translation(i0), b = motion.Translation(i1);
    out.SetTranslation(k, a + (b - a) * t);
  }
  return out;
}

}  // namespace motionedit::motion
