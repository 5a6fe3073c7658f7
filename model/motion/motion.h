// A body motion: per-frame local joint rotations (axis-angle, SMPL order, joint 0
// = root/global orientation) and root translation, at a frame rate.
//
// Layout matches AMASS: poses is N x 66 row-major (22 joints x 3), trans is N x 3,
// world z-up. Plain value type; not synchronised (copy or guard it to share).
#ifndef MOTIONEDIT_MODEL_MOTION_MOTION_H_
#define MOTIONEDIT_MODEL_MOTION_MOTION_H_

#include <vector>

#include "absl/status/status.h"
#include "model/motion/rotation.h"
#include "model/motion/skeleton.h"

namespace motionedit::motion {

inline constexpr int kPoseDims = kNumJoints * 3;  // 66

struct Motion {
  double fps = 30.0;
  int num_frames = 0;
  std::vector<double> poses;  // num_frames * 66, axis-angle, SMPL order
  std::vector<double> trans;  // num_frames * 3, world z-up, metres

  // Allocates zero (rest-pose, origin) frames.
  static Motion Zeros(int num_frames, double fps);

  Vec3 Rotation(int frame, int joint) const {
    const double* p = &poses[(static_cast<size_t>(frame) * kNumJoints + joint) * 3];
    return {p[0], p[1], p[2]};
  }
  void SetRotation(int frame, int joint, const Vec3& aa) {
    double* p = &poses[(static_cast<size_t>(frame) * kNumJoints + joint) * 3];
    p[0] = aa.x, p[1] = aa.y, p[2] = aa.z;
  }
  Vec3 Translation(int frame) const {
    const double* p = &trans[static_cast<size_t>(frame) * 3];
    return {p[0], p[1], p[2]};
  }
  void SetTranslation(int frame, const Vec3& t) {
    double* p = &trans[static_cast<size_t>(frame) * 3];
    p[0] = t.x, p[1] = t.y, p[2] = t.z;
  }
};

// Checks sizes, frame count (> 0), frame rate (finite, > 0) and that every value
// is finite. The message names the offending field, frame and joint.
absl::Status ValidateMotion(const Motion& m);

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_MOTION_H_
