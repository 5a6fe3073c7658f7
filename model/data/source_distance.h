// How far a motion lies from a model's training data (docs/evaluation.md
// "Source distance"): per joint group, the root-mean-square over frames and
// the group's feature dimensions of (x - mean) / std under the model's own
// normalisation statistics (the train split's). A source the training data
// covers sits near 1; edits of sources far beyond kSourceDistanceWarn
// stopped following their instructions in the probes. Pure functions;
// thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_SOURCE_DISTANCE_H_
#define MOTIONEDIT_MODEL_DATA_SOURCE_DISTANCE_H_

#include <array>

#include "model/data/stats.h"
#include "model/motion/features.h"

namespace motionedit::data {

inline constexpr int kNumJointGroups = 6;
// root (the path and orientation channels [0:15]), torso (spine, neck,
// head), left_arm / right_arm (collar to wrist), left_leg / right_leg (hip to
// foot): each body joint's 6D rotation and its position channels.
const std::array<const char*, kNumJointGroups>& JointGroupNames();

// Above this distance of the worst group `motionedit edit` warns that the
// edit may not follow the instruction: under the bundled model's statistics
// 99.7 % of its data's test sources lie below it (p99 2.30; measured with
// `motionedit-train data distance`, docs/evaluation.md).
inline constexpr double kSourceDistanceWarn = 3.0;

struct SourceDistance {
  double overall = 0;                          // over every dimension
  std::array<double, kNumJointGroups> group{};  // in JointGroupNames() order
  int worst() const;                           // the group farthest out
};

SourceDistance ComputeSourceDistance(const FeatureStats& stats, const motion::Features& features);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_SOURCE_DISTANCE_H_
