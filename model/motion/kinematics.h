// Forward kinematics on the SMPL 22-joint skeleton. Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_MOTION_KINEMATICS_H_
#define MOTIONEDIT_MODEL_MOTION_KINEMATICS_H_

#include <array>
#include <vector>

#include "absl/status/statusor.h"
#include "model/motion/motion.h"
#include "model/motion/skeleton.h"

namespace motionedit::motion {

// World pose of every joint of one frame.
struct FramePose {
  std::array<Vec3, kNumJoints> position;  // world, metres
  std::array<Mat3, kNumJoints> rotation;  // world (global) rotation of each joint
};

// One frame: local rotations (22 axis-angle vectors, joint 0 = root) + root
// translation -> world joint positions and rotations.
FramePose ForwardKinematicsFrame(const Skeleton& skeleton, const double* pose66,
                                 const Vec3& trans);

// All frames; returns num_frames * 22 * 3 world positions (row-major), the
// `joints` array of AMASS-style output. Validates the motion first.
absl::StatusOr<std::vector<double>> ForwardKinematics(const Skeleton& skeleton,
                                                      const Motion& motion);

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_KINEMATICS_H_
