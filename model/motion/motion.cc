#include "model/motion/motion.h"

#include <cmath>

#include "absl/strings/str_format.h"

namespace motionedit::motion {

Motion Motion::Zeros(int num_frames, double fps) {
  Motion m;
  m.fps = fps;
  m.num_frames = num_frames;
  m.poses.assign(static_cast<size_t>(num_frames) * kPoseDims, 0.0);
  m.trans.assign(static_cast<size_t>(num_frames) * 3, 0.0);
  return m;
}

absl::Status ValidateMotion(const Motion& m) {
  if (!std::isfinite(m.fps) || m.fps <= 0)
    return absl::InvalidArgumentError(absl::StrFormat("frame rate must be > 0, got %g", m.fps));
  if (m.num_frames <= 0)
    return absl::InvalidArgumentError(absl::StrFormat("motion has %d frames; need at least 1", m.num_frames));
  const size_t n = static_cast<size_t>(m.num_frames);
  if (m.poses.size() != n * kPoseDims)
    return absl::InvalidArgumentError(absl::StrFormat(
        "poses has %d values; expected %d frames x 66 = %d", m.poses.size(), n, n * kPoseDims));
  if (m.trans.size() != n * 3)
    return absl::InvalidArgumentError(absl::StrFormat(
        "trans has %d values; expected %d frames x 3 = %d", m.trans.size(), n, n * 3));
  for (size_t i = 0; i < m.poses.size(); ++i)
    if (!std::isfinite(m.poses[i]))
      return absl::InvalidArgumentError(absl::StrFormat(
          "poses has a non-finite value at frame %d, joint '%s'", i / kPoseDims,
          kJointNames[(i % kPoseDims) / 3]));
  for (size_t i = 0; i < m.trans.size(); ++i)
    if (!std::isfinite(m.trans[i]))
      return absl::InvalidArgumentError(
          absl::StrFormat("trans has a non-finite value at frame %d", i / 3));
  return absl::OkStatus();
}

}  // namespace motionedit::motion
