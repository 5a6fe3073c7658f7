#include "model/data/body_pose.h"

namespace motionedit::data {
namespace {

using motion::Mat3;
using motion::RotX;
using motion::RotY;
using motion::RotZ;
constexpr double kHalfPi = 1.57079632679489661923;

int J(const char* name) { return *motion::JointIndex(name); }

}  // namespace

void BodyPose::SetArm(Side side, double elevation, double swing, double elbow, double twist) {
  // Mirroring across the body's x axis flips the sign of y and z rotations.
  const double m = side == Side::kLeft ? 1.0 : -1.0;
  const bool left = side == Side::kLeft;
  // The collar takes a share of elevation above horizontal.
  const double lift = elevation > kHalfPi ? 0.25 * (elevation - kHalfPi) : 0.0;
  local[J(left ? "left_collar" : "right_collar")] = RotZ(m * lift);
  // With swing_twist_mix 0 and no arm twist this is exactly the original
  // RotX(-swing) * RotZ(...) * RotX(twist).
  local[J(left ? "left_shoulder" : "right_shoulder")] =
      RotX(-swing * (1.0 - swing_twist_mix)) * RotZ(m * (elevation - lift - kHalfPi)) *
      RotX(twist + arm_twist[left ? 0 : 1] - swing * swing_twist_mix);
  local[J(left ? "left_elbow" : "right_elbow")] = RotY(-m * elbow);
  local[J(left ? "left_wrist" : "right_wrist")] = RotY(-m * 0.15 * elbow);
}

void BodyPose::SetLeg(Side side, double hip_flexion, double abduction, double knee, double ankle) {
  const double m = side == Side::kLeft ? 1.0 : -1.0;
  const bool left = side == Side::kLeft;
  local[J(left ? "left_hip" : "right_hip")] = RotX(-hip_flexion) * RotZ(m * abduction);
  local[J(left ? "left_knee" : "right_knee")] = RotX(knee);
  local[J(left ? "left_ankle" : "right_ankle")] = RotX(ankle);
  local[J(left ? "left_foot" : "right_foot")] = RotX(-0.3 * ankle);
}

void BodyPose::SetSpine(double bend, double side_bend, double twist) {
  const char* const joints[] = {"spine1", "spine2", "spine3"};
  for (int k = 0; k < 3; ++k) {
    const double w = spine_share[k];
    local[J(joints[k])] = RotX(w * (bend / 3)) * RotZ(w * (-side_bend / 3)) * RotY(w * (twist / 3));
  }
}

void BodyPose::SetHead(double pitch_angle, double yaw_angle) {
  local[J("neck")] = RotX(0.5 * pitch_angle) * RotY(0.5 * yaw_angle);
  local[J("head")] = RotX(0.5 * pitch_angle) * RotY(0.5 * yaw_angle);
}

Mat3 BodyPose::RootTilt() const {
  return RotX(kHalfPi) * RotX(pitch) * RotZ(-roll) * RotY(yaw);
}

}  // namespace motionedit::data
