// Time resampling of motions: frame-rate conversion (Resample) and retiming to
// a frame count (Retime, RetimeFeatures); slerp for rotations, linear for
// translation. Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_MOTION_RESAMPLE_H_
#define MOTIONEDIT_MODEL_MOTION_RESAMPLE_H_

#include "absl/status/statusor.h"
#include "model/motion/features.h"
#include "model/motion/motion.h"
#include "model/motion/skeleton.h"

namespace motionedit::motion {

// Resamples to `target_fps`, keeping the duration: output frame k sits at time
// k / target_fps, for k = 0 .. floor((N - 1) * target_fps / fps). The first frame
// is kept exactly; rotations are slerped per joint along the shorter arc.
absl::StatusOr<Motion> Resample(const Motion& motion, double target_fps);

// Plays the motion in `num_frames` frames at its own frame rate (faster when
// fewer): output frame k is the input at fractional frame k (N - 1) /
// (num_frames - 1), so the first and last frames are kept exactly. A
// one-frame output is the first frame; num_frames must be in [1, 100000].
absl::StatusOr<Motion> Retime(const Motion& motion, int num_frames);

// Retime on features: decodes, retimes and encodes again on `skeleton`. The
// result starts where the input does (height included) and keeps its fps;
// num_frames equal to the input's returns the input unchanged.
absl::StatusOr<Features> RetimeFeatures(const Features& features, int num_frames, const Skeleton& skeleton);

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_RESAMPLE_H_
