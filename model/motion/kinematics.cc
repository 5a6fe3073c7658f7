#include "model/motion/kinematics.h"

namespace motionedit::motion {

FramePose ForwardKinematicsFrame(const Skeleton& skeleton, const double* pose66,
                                 const Vec3& trans) {
  FramePose out;
  for (int j = 0; j < kNumJoints; ++j) {
    const Mat3 local = AxisAngleToMatrix({pose66[3 * j], pose66[3 * j + 1], pose66[3 * j + 2]});
    const int p = kJointParents[j];
    if (p < 0) {
      out.rotation[j] = local;
      out.position[j] = trans + skeleton.offset(0);
    } else {
      out.rotation[j] = out.rotation[p] * local;
      out.position[j] = out.position[p] + out.rotation[p] * skeleton.offset(j);
    }
  }
  return out;
}

absl::StatusOr<std::vector<double>> ForwardKinematics(const Skeleton& skeleton,
                                                      const Motion& motion) {
  if (absl::Status s = ValidateMotion(motion); !s.ok()) return s;
  std::vector<double> joints(static_cast<size_t>(motion.num_frames) * kNumJoints * 3);
  for (int f = 0; f < motion.num_frames; ++f) {
    const FramePose pose = ForwardKinematicsFrame(
        skeleton, &motion.poses[static_cast<size_t>(f) * kPoseDims], motion.Translation(f));
    for (int j = 0; j < kNumJoints; ++j) {
      double* dst = &joints[(static_cast<size_t>(f) * kNumJoints + j) * 3];
      dst[0] = pose.position[j].x;
      dst[1] = pose.position[j].y;
      dst[2] = pose.position[j].z;
    }
  }
  return joints;
}

}  // namespace motionedit::motion
