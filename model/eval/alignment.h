// Distance between two motions on a set of joints after time alignment
// (docs/evaluation.md): dynamic time warping in a band of +-`band` frames
// around the same time (it absorbs small phase jitter but not the timing
// changes the edits make), open-ended (the path ends when either motion
// does), the frame cost being the mean Euclidean distance of the chosen
// points; the result is the cost per path step, in metres. Pure; thread-safe.
#ifndef MOTIONEDIT_MODEL_EVAL_ALIGNMENT_H_
#define MOTIONEDIT_MODEL_EVAL_ALIGNMENT_H_

#include <array>

#include "model/eval/eval_joints.h"

namespace motionedit::eval {

// Which of the kNumEvalPoints points count.
using JointSet = std::array<bool, kNumEvalPoints>;

// -1 when `joints` is empty or a motion has no frames.
double AlignedJointDistance(const EvalJoints& a, const EvalJoints& b, const JointSet& joints, int band);

}  // namespace motionedit::eval

#endif  // MOTIONEDIT_MODEL_EVAL_ALIGNMENT_H_
