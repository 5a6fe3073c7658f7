// Free arm gestures for training sources (`data sources --free_arms S`,
// docs/dataset.md "Generated sources"): an arm that moves through random key
// poses instead of an action's choreography, as people gesture, point, reach
// and fidget while they stand, walk or squat. The key poses are drawn in the
// anatomical angles of BodyPose::SetArm within the ranges a body reaches
// (elevation 3-160 degrees, swing -25 to +85 degrees, elbow flexion 0-135
// degrees, twist within 40 degrees) and eased from one to the next, with
// holds and small beats, so that the arms leave the 13 programs' manifold
// while staying plausible. Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_FREE_GESTURE_H_
#define MOTIONEDIT_MODEL_DATA_FREE_GESTURE_H_

#include "model/data/body_pose.h"
#include "model/data/rng.h"
#include "model/motion/motion.h"

namespace motionedit::data {

// The anatomical ranges the key poses are drawn in (radians).
inline constexpr double kFreeMaxElevation = 2.8, kFreeMinSwing = -0.45, kFreeMaxSwing = 1.5,
                        kFreeMaxElbow = 2.35, kFreeMaxTwist = 0.7;

// Replaces the collar, shoulder, elbow and wrist rotations of `side`'s arm at
// every frame with a free gesture drawn from `rng`; the rest of the motion is
// kept.
void AddFreeArmGesture(motion::Motion& m, Side side, Rng& rng);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_FREE_GESTURE_H_
