// The points the evaluation compares (docs/evaluation.md), per frame, with
// the motion placed canonically (start at the origin, heading 0): points
// 0..21 are the "local" body: the root's world position and, for joints
// 1..21, the position relative to the root with the frame's heading removed,
// so that a change of path or facing is not counted again on every joint;
// points 22..43 are the 22 world positions (what a change of the root's path,
// facing or tilt moves). From the decoded rotations
// by forward kinematics on the default skeleton, not from the feature's
// position channels (which a generated motion need not keep consistent).
// Plain value type and pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_EVAL_EVAL_JOINTS_H_
#define MOTIONEDIT_MODEL_EVAL_EVAL_JOINTS_H_

#include <vector>

#include "absl/status/statusor.h"
#include "model/motion/features.h"
#include "model/motion/skeleton.h"

namespace motionedit::eval {

inline constexpr int kNumEvalPoints = 2 * motion::kNumJoints;
inline constexpr int kWorldPoint0 = motion::kNumJoints;  // world position of joint j: kWorldPoint0 + j

struct EvalJoints {
  int num_frames = 0;
  std::vector<double> xyz;  // num_frames x kNumEvalPoints x 3, metres
  const double* At(int frame, int point) const {
    return &xyz[(static_cast<size_t>(frame) * kNumEvalPoints + point) * 3];
  }
};

absl::StatusOr<EvalJoints> ComputeEvalJoints(const motion::Features& features);

}  // namespace motionedit::eval

#endif  // MOTIONEDIT_MODEL_EVAL_EVAL_JOINTS_H_
