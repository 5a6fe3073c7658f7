// Ground truth carried by every triplet: which joints and which frames an edit
// changes, SimMotionEdit-style per-frame similarity classes, and the per-channel
// Soft-DTW targets of the 126 rotation channels. Computed from the source and
// target features alone, so the same code labels synthetic and converted data.
// Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_GROUND_TRUTH_H_
#define MOTIONEDIT_MODEL_DATA_GROUND_TRUTH_H_

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "model/motion/features.h"
#include "model/softdtw/softdtw.h"

namespace motionedit::data {

// Similarity classes of a source frame against the target (its DTW-aligned
// frames) by the largest joint displacement: 0 = kept, 1 = partly changed,
// 2 = changed.
inline constexpr int kNumSimilarityClasses = 3;
inline constexpr double kSimilarityKeptMetres = 0.05;     // below: kept
inline constexpr double kSimilarityChangedMetres = 0.15;  // at or above: changed
// A joint is changed when its DTW-aligned rotation trajectories differ by more
// than this (mean 6D distance; about 3 degrees) or peak above kJointPeakThreshold.
inline constexpr double kJointMeanThreshold = 0.05;
inline constexpr double kJointPeakThreshold = 0.15;

struct EditLabels {
  std::array<uint8_t, motion::kNumJoints> changed_joints{};  // 0 = root (orientation, path)
  std::vector<uint8_t> source_frame_changed;  // per source frame
  std::vector<uint8_t> target_frame_changed;  // per target frame
  std::vector<uint8_t> frame_similarity;      // per source frame, 0/1/2
};

// Classic DTW between two sequences of `dims`-vectors (Euclidean frame cost);
// returns the optimal path as (i, j) pairs from (0, 0) to (n-1, m-1).
std::vector<std::pair<int, int>> DtwPath(const std::vector<double>& x, int n,
                                         const std::vector<double>& y, int m, int dims);

// Labels an edit. `timing`: the edit changes when things happen (faster,
// later, ...), so every moving joint and every frame counts as changed.
absl::StatusOr<EditLabels> LabelEdit(const motion::Features& source,
                                     const motion::Features& target, bool timing);

// Per-channel Soft-DTW targets of the 126 local-rotation channels [15:141], in
// all three modes, for many pairs at once (threaded across pairs).
struct SoftDtwTargets {
  std::vector<std::array<double, motion::kNumRotationChannels>> raw, divergence, debiased;
};
absl::StatusOr<SoftDtwTargets> ComputeSoftDtwTargets(
    const std::vector<const motion::Features*>& sources,
    const std::vector<const motion::Features*>& targets, double gamma, int num_threads);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_GROUND_TRUTH_H_
