// The SMPL 22-joint body skeleton (hands excluded) and its bone offsets.
//
// Topology and joint order are fixed (SMPL order, see kJointNames); only the
// offsets vary between skeletons. Conventions: rest pose is a T-pose; in the
// body frame y is up, the body faces +z and its left is +x; offsets are metres
// from the parent joint; offsets[0] is the pelvis rest position relative to the
// root translation (world pelvis = trans + R_root * 0 + offsets[0]).
//
// Skeleton is an immutable value type: safe to share across threads once built.
#ifndef MOTIONEDIT_MODEL_MOTION_SKELETON_H_
#define MOTIONEDIT_MODEL_MOTION_SKELETON_H_

#include <array>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "model/motion/rotation.h"

namespace motionedit::motion {

inline constexpr int kNumJoints = 22;      // pelvis + 21 body joints
inline constexpr int kNumBodyJoints = 21;  // joints 1..21 (local rotations)

// SMPL joint names in SMPL order.
extern const std::array<const char*, kNumJoints> kJointNames;
// Parent index of each joint; -1 for the pelvis.
extern const std::array<int, kNumJoints> kJointParents;

// Index of a joint by SMPL name ("left_elbow"); NotFound naming the joint.
absl::StatusOr<int> JointIndex(std::string_view name);

class Skeleton {
 public:
  // The project's bundled default skeleton (assets/skeleton/default.json,
  // compiled into the library so binaries need no data files).
  static const Skeleton& Default();
  // Parses a skeleton JSON document (format in docs/formats.md).
  static absl::StatusOr<Skeleton> FromJson(std::string_view json_text);
  // Reads and parses a skeleton file.
  static absl::StatusOr<Skeleton> Load(const std::string& path);
  // Builds from offsets in SMPL order; validates finiteness.
  static absl::StatusOr<Skeleton> FromOffsets(
      const std::array<Vec3, kNumJoints>& offsets, std::string name);

  const std::string& name() const { return name_; }
  const std::array<Vec3, kNumJoints>& offsets() const { return offsets_; }
  const Vec3& offset(int joint) const { return offsets_[joint]; }
  // Serialises in the same JSON format that FromJson reads.
  std::string ToJson() const;
  // Height of the pelvis above the floor when standing in the rest pose, with
  // the lowest joint (the foot) 2 cm above the floor.
  double StandingPelvisHeight() const;

 private:
  Skeleton() = default;
  std::string name_;
  std::array<Vec3, kNumJoints> offsets_{};
};

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_SKELETON_H_
