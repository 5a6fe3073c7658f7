// BVH (Biovision hierarchy) export and import for the SMPL 22-joint skeleton.
//
// Export: joints named as in kJointNames, nested as in kJointParents, with End
// Sites below the leaves (head, wrists, feet). Units are metres (import into
// Blender at scale 1). BVH and Blender are y-up while our world is z-up (AMASS):
// the world is mapped to BVH axes by C = RotX(-90 deg) (world z -> BVH y, world
// y -> BVH -z). Joint offsets and local rotations are in the body frame, which
// is already y-up, so they are written unchanged; only the root changes:
//   root rotation (BVH) = C * R_root,   root position (BVH) = C * (trans + offsets[0]).
// The root position channels are absolute (Blender's convention); the ROOT
// OFFSET line carries C * offsets[0]. Channels: root `Xposition Yposition
// Zposition Zrotation Xrotation Yrotation`, other joints `Zrotation Xrotation
// Yrotation`, degrees, R = Rz * Rx * Ry; `Frame Time` = 1 / fps. Values are
// written with 6 decimals.
//
// Import accepts files of this skeleton from any exporter: every joint must be
// an SMPL body joint with the SMPL parent, each joint's channels may come in
// any order (they are applied as listed), only the root may have position
// channels; End Sites are ignored. The conversion C is undone.
//
// All functions are pure apart from the named file; thread-safe.
#ifndef MOTIONEDIT_MODEL_MOTION_BVH_H_
#define MOTIONEDIT_MODEL_MOTION_BVH_H_

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "model/motion/motion.h"
#include "model/motion/rotation.h"
#include "model/motion/skeleton.h"

namespace motionedit::motion {

// C: world (z-up) -> BVH (y-up) axes.
Mat3 WorldToBvhAxes();

// Euler angles (radians) of R = Rz(z) * Rx(x) * Ry(y), returned as {x, y, z}
// members of Vec3 holding the angle about that axis. Robust at gimbal lock
// (x = +-90 deg): the y angle is then solved from the residual, so the angles
// always reproduce R.
Vec3 EulerZXYFromMatrix(const Mat3& r);
Mat3 MatrixFromEulerZXY(const Vec3& angles);

// BVH text of a motion (validated first).
absl::StatusOr<std::string> FormatBvh(const Motion& motion, const Skeleton& skeleton);
absl::Status WriteBvh(const std::string& path, const Motion& motion, const Skeleton& skeleton);

// An imported BVH: the motion and the skeleton built from the file's offsets.
struct BvhMotion {
  Motion motion;
  Skeleton skeleton;
};

// Parses BVH text; `source` names it in errors (which also give the line).
absl::StatusOr<BvhMotion> ParseBvh(std::string_view text, std::string_view source = "BVH");
absl::StatusOr<BvhMotion> ReadBvh(const std::string& path);

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_BVH_H_
