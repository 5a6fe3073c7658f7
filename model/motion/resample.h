// Frame-rate resampling: slerp for rotations, linear for translation.
// Pure function; thread-safe.
#ifndef MOTIONEDIT_MODEL_MOTION_RESAMPLE_H_
#define MOTIONEDIT_MODEL_MOTION_RESAMPLE_H_

#include "absl/status/statusor.h"
#include "model/motion/motion.h"

namespace motionedit::motion {

// Resamples to `target_fps`, keeping the duration: output frame k sits at time
// k / target_fps, for k = 0 .. floor((N - 1) * target_fps / fps). The first frame
// is kept exactly; rotations are slerped per joint along the shorter arc.
absl::StatusOr<Motion> Resample(const Motion& motion, double target_fps);

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_RESAMPLE_H_
