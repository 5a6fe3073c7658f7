#include "proto/codec/motion_codec.h"

#include "absl/strings/str_format.h"

namespace motionedit::codec {

v1::Motion MotionToProto(const motion::Motion& m) {
  v1::Motion out;
  out.set_fps(static_cast<float>(m.fps));
  out.set_num_frames(m.num_frames);
  out.mutable_poses()->Assign(m.poses.begin(), m.poses.end());
  out.mutable_trans()->Assign(m.trans.begin(), m.trans.end());
  return out;
}

v1::Motion FeaturesToProto(const motion::Features& f, double fps) {
  v1::Motion out;
  out.set_fps(static_cast<float>(fps));
  out.set_num_frames(f.num_frames);
  out.mutable_features()->Assign(f.data.begin(), f.data.end());
  return out;
}

absl::StatusOr<motion::Motion> MotionFromProto(const v1::Motion& m) {
  const size_t n = m.num_frames() > 0 ? static_cast<size_t>(m.num_frames()) : 0;
  if (n == 0) return absl::InvalidArgumentError("motion.num_frames must be > 0");
  if (static_cast<size_t>(m.poses_size()) != n * 66 || static_cast<size_t>(m.trans_size()) != n * 3)
    return absl::InvalidArgumentError(absl::StrFormat(
        "motion has %d poses and %d trans values; %d frames need %d and %d", m.poses_size(), m.trans_size(), n,
        n * 66, n * 3));
  motion::Motion out;
  out.fps = m.fps();
  out.num_frames = m.num_frames();
  out.poses.assign(m.poses().begin(), m.poses().end());
  out.trans.assign(m.trans().begin(), m.trans().end());
  return out;
}

}  // namespace motionedit::codec
