// BVH from any humanoid rig onto the SMPL skeleton, by positions
// (docs/formats.md "BVH from any rig").
//
// 1. Joint map: which rig joint is each SMPL joint. Recognised automatically
//    for Mixamo (`mixamorig:Hips`, `LeftUpLeg`, ...; any "namespace:" prefix),
//    CMU-style (`Hips`, `LHipJoint`, `LeftUpLeg`, `LowerBack`, ...) and
//    Unity-Humanoid-style names (`Hips`, `UpperLeg_L`, `LowerArm_R`, ...), or
//    given as JSON {"pelvis": "Hips", "left_hip": "LeftUpLeg", ...}. spine1..3
//    may be left out (they are placed along the rig's spine from the hips to
//    the neck at our skeleton's proportions); left_foot/right_foot may be
//    left out (the ankle's End Site, or its first child, stands in).
// 2. Units: from the rig's height proxy (leg + spine + neck bone lengths)
//    against ours: metres or centimetres. The positions are then scaled so
//    that the rig's proportions match our skeleton's height, so our feet
//    reach the floor where the rig's did.
// 3. World joint positions by forward kinematics of the rig (every joint,
//    extra ones included: fingers, twist bones, an extra root above the hips
//    compose as they are), BVH y-up mapped to our z-up (the inverse of
//    WorldToBvhAxes).
// 4. Our local rotations from bone directions, top-down: the pelvis and the
//    upper spine (several children) get the rotation that aligns their rest
//    frame (up along the spine, left from the right child to the left one)
//    with the observed one; elsewhere the minimal swing from the parent's
//    frame that points the bone at its child; hips and shoulders also twist
//    so that the knee's and the elbow's hinge lies across the limb's bend
//    plane. Leaves (head, wrists, feet) keep their parent's frame. The
//    translation puts our pelvis on the rig's.
//
// Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_MOTION_RETARGET_H_
#define MOTIONEDIT_MODEL_MOTION_RETARGET_H_

#include <array>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "model/motion/bvh_rig.h"
#include "model/motion/motion.h"
#include "model/motion/skeleton.h"

namespace motionedit::motion {

struct JointMap {
  std::string scheme;                         // "mixamo", "cmu", "unity" or "file"
  std::array<std::string, kNumJoints> joint;  // the rig joint of each SMPL joint; "" = derived
};

// The map of a rig whose names follow one of the known schemes; NotFound
// naming the schemes and the missing joints of the closest one otherwise.
absl::StatusOr<JointMap> DetectJointMap(const BvhRig& rig);
// A JSON joint map {"<smpl joint>": "<rig joint>", ...}; errors name the key.
absl::StatusOr<JointMap> ParseJointMap(std::string_view json, std::string_view source = "joint map");
absl::StatusOr<JointMap> ReadJointMap(const std::string& path);

struct RetargetReport {
  std::string scheme;
  std::string units;  // "m" or "cm"
  double scale = 1;   // metres of ours per unit of the file
};

// The rig's motion on `skeleton`; report (optional) says how it was read.
absl::StatusOr<Motion> RetargetBvhRig(const BvhRig& rig, const JointMap& map, const Skeleton& skeleton,
                                      RetargetReport* report = nullptr);

// True when every joint of the rig (End Sites aside) has an SMPL name: such
// files are read exactly by ReadBvh instead.
bool IsSmplRig(const BvhRig& rig);

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_RETARGET_H_
