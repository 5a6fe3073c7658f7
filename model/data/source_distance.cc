#include "model/data/source_distance.h"

#include <cmath>
#include <vector>

namespace motionedit::data {
namespace {

// The group of each feature dimension.
std::array<int, motion::kFeatureDims> GroupOfDim() {
  // Joints 1..21 by group (0 = root, the pelvis's own position channels too).
  constexpr int kJointGroup[motion::kNumJoints] = {0, 4, 5, 1, 4, 5, 1, 4, 5, 1, 4, 5, 1, 2, 3, 1, 2, 3, 2, 3, 2, 3};
  std::array<int, motion::kFeatureDims> g{};
  for (int d = 0; d < motion::kFeatureDims; ++d) {
    if (d < motion::kLocalRotOffset) g[d] = 0;
    else if (d < motion::kJointPosOffset) g[d] = kJointGroup[1 + (d - motion::kLocalRotOffset) / 6];
    else g[d] = kJointGroup[(d - motion::kJointPosOffset) / 3];
  }
  return g;
}

}  // namespace

const std::array<const char*, kNumJointGroups>& JointGroupNames() {
  static const std::array<const char*, kNumJointGroups> kNames = {"root",    "torso",    "left_arm",
                                                                  "right_arm", "left_leg", "right_leg"};
  return kNames;
}

int SourceDistance::worst() const {
  int w = 0;
  for (int g = 1; g < kNumJointGroups; ++g)
    if (group[g] > group[w]) w = g;
  return w;
}

SourceDistance ComputeSourceDistance(const FeatureStats& stats, const motion::Features& f) {
  static const std::array<int, motion::kFeatureDims> kGroup = GroupOfDim();
  std::array<double, kNumJointGroups> sum{};
  std::array<int64_t, kNumJointGroups> count{};
  double total = 0;
  for (int i = 0; i < f.num_frames; ++i) {
    const float* row = f.Frame(i);
    for (int d = 0; d < motion::kFeatureDims; ++d) {
      const double z = (row[d] - stats.Mean(i, d)) / stats.Std(i, d);
      sum[kGroup[d]] += z * z;
      ++count[kGroup[d]];
      total += z * z;
    }
  }
  SourceDistance out;
  if (f.num_frames == 0) return out;
  for (int g = 0; g < kNumJointGroups; ++g) out.group[g] = std::sqrt(sum[g] / count[g]);
  out.overall = std::sqrt(total / (static_cast<double>(f.num_frames) * motion::kFeatureDims));
  return out;
}

}  // namespace motionedit::data
