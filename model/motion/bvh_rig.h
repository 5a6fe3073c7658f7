// A BVH file of any skeleton, as written: joint names, parents, offsets,
// channels and the frames' values, plus forward kinematics to world joint
// positions. The input of the any-rig retargeting (retarget.h); the SMPL
// importer (bvh.h) reads our own skeleton exactly instead.
//
// Any joint may have position channels (applied as absolute local offsets, as
// BVH exporters write them); rotation channels are applied in the order
// listed (R = R_first * R_second * ...), in degrees. End Sites are kept as
// leaf joints named "<parent>/End" without channels (they give the tips of the
// head, hands and feet).
//
// Pure functions; BvhRig is a value type, safe to share once built.
#ifndef MOTIONEDIT_MODEL_MOTION_BVH_RIG_H_
#define MOTIONEDIT_MODEL_MOTION_BVH_RIG_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "model/motion/bvh_tokens.h"
#include "model/motion/rotation.h"

namespace motionedit::motion {

struct BvhRig {
  struct Joint {
    std::string name;
    int parent = -1;  // index into joints, -1 for the root
    Vec3 offset;      // from the parent, the file's units and axes
    std::vector<BvhChannel> channels;
    bool end_site = false;
  };
  std::vector<Joint> joints;  // depth-first file order: parents before children
  int num_frames = 0;
  double fps = 0;
  std::vector<double> values;  // num_frames x (sum of channel counts), file order

  int Find(std::string_view name) const;  // -1 when absent
  // World positions of every joint, frame-major: [f * joints.size() + j], in
  // the file's units and axes.
  std::vector<Vec3> WorldPositions() const;
};

// Parses BVH text of any skeleton; `source` names it in errors (with the line).
absl::StatusOr<BvhRig> ParseBvhRig(std::string_view text, std::string_view source = "BVH");

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_BVH_RIG_H_
