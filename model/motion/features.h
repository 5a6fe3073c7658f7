// The 207-dim per-frame motion feature, in the layout of MotionFix/TMED:
//   [0:3]     pelvis translation delta in the previous frame's heading frame
//   [3:9]     global (root) orientation without its heading (z) part, 6D
//   [9:15]    heading change from the previous frame, 6D
//   [15:141]  21 body-joint local rotations (joints 1..21), 6D each
//   [141:207] 22 joint positions relative to the pelvis, heading removed
// 6D = first two rows of the rotation matrix. Exact formulas, frame 0 and how
// decoding places the start: docs/motion-representation.md.
//
// Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_MOTION_FEATURES_H_
#define MOTIONEDIT_MODEL_MOTION_FEATURES_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "model/motion/motion.h"
#include "model/motion/skeleton.h"

namespace motionedit::motion {

inline constexpr int kFeatureDims = 207;
inline constexpr int kTransDeltaOffset = 0;     // 3
inline constexpr int kRootTiltOffset = 3;       // 6
inline constexpr int kHeadingDeltaOffset = 9;   // 6
inline constexpr int kLocalRotOffset = 15;      // 21 x 6 = 126
inline constexpr int kNumRotationChannels = 126;
inline constexpr int kJointPosOffset = 141;     // 22 x 3 = 66

// Feature channel of 6D component `k` (0..5) of body joint `joint` (1..21).
inline constexpr int RotationChannel(int joint, int k) {
  return kLocalRotOffset + (joint - 1) * 6 + k;
}

// A sequence of 207-dim features, row-major num_frames x 207.
struct Features {
  double fps = 30.0;
  int num_frames = 0;
  std::vector<float> data;

  const float* Frame(int f) const { return &data[static_cast<size_t>(f) * kFeatureDims]; }
  float* Frame(int f) { return &data[static_cast<size_t>(f) * kFeatureDims]; }
};

// Where a decoded motion starts: the heading (rotation about world z, radians,
// 0 = facing world -y as an upright SMPL body with root rotation Rx(+90 deg) does)
// and the ground (x, y) position of the root translation at frame 0. The feature
// does not carry these (MotionFix canonicalises them); the height does travel.
struct Placement {
  double heading = 0.0;
  double x = 0.0;
  double y = 0.0;
};

// Heading angle of a root rotation (see Placement for the zero direction).
double HeadingOf(const Mat3& root_rotation);
// The placement of a motion's first frame, so that an edit can be decoded back
// into the source's own placement.
Placement PlacementOf(const Motion& motion);

// Encodes a motion (validated first). The skeleton gives the joint positions.
absl::StatusOr<Features> EncodeFeatures(const Motion& motion, const Skeleton& skeleton);

// Decodes rotations and translation; the skeleton is not needed (positions in
// [141:207] are not used by decoding, joints are recomputed by FK on demand).
// Fails with a message naming frame and slice on non-finite or degenerate 6D.
absl::StatusOr<Motion> DecodeFeatures(const Features& features,
                                      const Placement& placement = {});

// Checks size, frame count and finiteness of a feature array.
absl::Status ValidateFeatures(const Features& features);

// A readable name of feature dimension `dim` (0..206), e.g. "translation
// delta y", "left_shoulder rotation 6D[2]", "left_knee position z".
std::string FeatureDimName(int dim);

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_FEATURES_H_
