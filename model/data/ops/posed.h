// A motion together with its forward kinematics, and the small rotation tools
// the edit operators (edit_operator.h) share: rotating a joint by a world-space
// rotation, quaternion averages and powers, smooth time envelopes.
//
// PosedMotion is a plain value type, not synchronised: one per thread.
#ifndef MOTIONEDIT_MODEL_DATA_OPS_POSED_H_
#define MOTIONEDIT_MODEL_DATA_OPS_POSED_H_

#include <vector>

#include "model/motion/kinematics.h"
#include "model/motion/motion.h"
#include "model/motion/skeleton.h"

namespace motionedit::data::ops {

inline constexpr int kPelvis = 0, kLeftHip = 1, kRightHip = 2, kSpine1 = 3, kLeftKnee = 4, kRightKnee = 5,
                     kSpine2 = 6, kLeftAnkle = 7, kRightAnkle = 8, kSpine3 = 9, kLeftFoot = 10, kRightFoot = 11,
                     kNeck = 12, kLeftCollar = 13, kRightCollar = 14, kHead = 15, kLeftShoulder = 16,
                     kRightShoulder = 17, kLeftElbow = 18, kRightElbow = 19, kLeftWrist = 20, kRightWrist = 21;

// side 0 = left, 1 = right.
inline int Hip(int side) { return side == 0 ? kLeftHip : kRightHip; }
inline int Knee(int side) { return side == 0 ? kLeftKnee : kRightKnee; }
inline int Ankle(int side) { return side == 0 ? kLeftAnkle : kRightAnkle; }
inline int Foot(int side) { return side == 0 ? kLeftFoot : kRightFoot; }
inline int Collar(int side) { return side == 0 ? kLeftCollar : kRightCollar; }
inline int Shoulder(int side) { return side == 0 ? kLeftShoulder : kRightShoulder; }
inline int Elbow(int side) { return side == 0 ? kLeftElbow : kRightElbow; }
inline int Wrist(int side) { return side == 0 ? kLeftWrist : kRightWrist; }

struct PosedMotion {
  PosedMotion(motion::Motion m, const motion::Skeleton& s) : motion(std::move(m)), skeleton(&s) { Refresh(); }
  // Recomputes `frames` after `motion` changed.
  void Refresh();
  int num_frames() const { return motion.num_frames; }
  const motion::Vec3& P(int frame, int joint) const { return frames[frame].position[joint]; }
  const motion::Mat3& R(int frame, int joint) const { return frames[frame].rotation[joint]; }

  motion::Motion motion;
  const motion::Skeleton* skeleton;
  std::vector<motion::FramePose> frames;  // world pose of every frame
};

motion::Vec3 Normalized(const motion::Vec3& v);
// Rotation by `angle` radians about the unit `axis`.
motion::Mat3 AxisRotation(const motion::Vec3& axis, double angle);
// The rotation that carries direction a onto direction b (shortest arc).
motion::Mat3 RotationBetween(const motion::Vec3& a, const motion::Vec3& b);
// Angle in radians between two directions.
double AngleBetween(const motion::Vec3& a, const motion::Vec3& b);

// Sets `joint`'s local rotation at `frame` so that its world rotation becomes
// world_delta * (its world rotation in `pose`). The parent's world rotation is
// taken from `pose`, so the joint's children follow; call on parents first
// only when their own pose has been refreshed.
void RotateJointInWorld(motion::Motion& m, const motion::FramePose& pose, int frame, int joint,
                        const motion::Mat3& world_delta);
// Sets `joint`'s local rotation so its world rotation is `world` given the
// parent's world rotation `parent_world`.
void SetWorldRotation(motion::Motion& m, int frame, int joint, const motion::Mat3& parent_world,
                      const motion::Mat3& world);

// Quaternion average of one joint's local rotations over frames [from, to).
motion::Quat MeanRotation(const motion::Motion& m, int joint, int from, int to);
// q raised to the power t (its angle scaled by t, same axis).
motion::Quat QuatPow(const motion::Quat& q, double t);
motion::Quat QuatConj(const motion::Quat& q);

// 0 before `start`, 1 from start + ramp to end - ramp, 0 after `end`, with
// smoothstep ramps of `ramp` frames (a ramp of 0 at the clip's edge is a hard
// window). `n` values.
std::vector<double> WindowEnvelope(int n, int start, int end, int ramp);
double Smoothstep(double x);

// Mirrors a whole motion left-right about the vertical plane of its first
// heading through its first position (joints swapped, rotations reflected).
motion::Motion MirrorMotion(const motion::Motion& m);
// Swaps and reflects one limb chain pair only (arm or leg joints).
void MirrorLimbs(motion::Motion& m, bool arms);

// Horizontal pelvis speed, m/s, averaged over the clip.
double MeanGroundSpeed(const motion::Motion& m);
// How much the arms move, metres: each wrist's mean distance from its mean
// position in the chest's (spine3's) frame, averaged over both wrists.
double ArmSpread(const PosedMotion& m);
// The q-quantile (0..1) of values, linearly interpolated; 0 when empty.
double Quantile(std::vector<double> values, double q);
// The wrist's height above the pelvis, per frame (side 0 = left).
std::vector<double> WristHeights(const PosedMotion& m, int side);
// How far the wrist of `side` rises from `from` to `to`: the difference of
// the 75th percentiles of its height above the pelvis (what the probes judge
// an arm raise by), metres; negative when it falls.
double WristRise(const PosedMotion& from, const PosedMotion& to, int side);

}  // namespace motionedit::data::ops

#endif  // MOTIONEDIT_MODEL_DATA_OPS_POSED_H_
