// Building blocks for procedural poses on the SMPL skeleton: a frame's local
// joint rotations plus root tilt, and setters that speak in anatomical angles
// (arm elevation and swing, elbow flexion, hip flexion and abduction, knee and
// ankle, spine bend) so that actions read like choreography.
//
// Angles are radians. Conventions (body frame: y up, +z forward, +x left):
//   arm elevation e: 0 = hanging at the side, pi/2 = horizontal sideways, pi = up;
//   arm swing f: positive = forward (sagittal); elbow/knee flexion >= 0;
//   hip flexion positive = thigh forward; abduction positive = outward;
//   spine bend positive = forward; root pitch positive = leaning forward.
// Value type; not synchronised.
#ifndef MOTIONEDIT_MODEL_DATA_BODY_POSE_H_
#define MOTIONEDIT_MODEL_DATA_BODY_POSE_H_

#include <array>

#include "model/motion/rotation.h"
#include "model/motion/skeleton.h"

namespace motionedit::data {

enum class Side { kLeft = 0, kRight = 1 };
inline Side Other(Side s) { return s == Side::kLeft ? Side::kRight : Side::kLeft; }
inline const char* SideName(Side s) { return s == Side::kLeft ? "left" : "right"; }

struct BodyPose {
  // Local rotations of joints 1..21 (index 0 unused: see pitch/roll/yaw).
  std::array<motion::Mat3, motion::kNumJoints> local;
  // Root tilt relative to upright, in the body frame.
  double pitch = 0, roll = 0, yaw = 0;
  // How this body carries the poses the setters ask for (a style's pose
  // variety; the defaults are the generator's original carriage):
  //   swing_twist_mix: share of an arm swing done as a turn about the upper
  //     arm after its elevation instead of a swing in the parent's frame (a
  //     hand-written axis-angle arm raise is roughly half of each);
  //   arm_twist: a constant twist of each upper arm about its bone (left, right);
  //   spine_share: how a spine bend is spread over spine1..spine3 (each joint
  //     turns by share * bend / 3; the three sum to 3).
  double swing_twist_mix = 0;
  std::array<double, 2> arm_twist{};
  std::array<double, 3> spine_share{1.0, 1.0, 1.0};

  void SetArm(Side side, double elevation, double swing, double elbow, double twist = 0);
  void SetLeg(Side side, double hip_flexion, double abduction, double knee, double ankle);
  // Spread over spine1..spine3: forward bend, sideways bend (positive = to the
  // left), twist (positive = turn to the left).
  void SetSpine(double bend, double side_bend = 0, double twist = 0);
  void SetHead(double pitch, double yaw = 0);
  // Root orientation (local to the heading frame): Rx(+90 deg) * tilt.
  motion::Mat3 RootTilt() const;
};

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_BODY_POSE_H_
