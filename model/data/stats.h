// Per-dimension normalisation statistics of the 207-dim features (mean and a
// safe standard deviation), computed over a dataset split and stored with a
// checkpoint as safetensors. FeatureStats is a value type; functions are
// thread-safe.
#ifndef MOTIONEDIT_MODEL_DATA_STATS_H_
#define MOTIONEDIT_MODEL_DATA_STATS_H_

#include <array>
#include <string>

#include "absl/status/statusor.h"
#include "model/data/dataset.h"
#include "model/io/safetensors.h"

namespace motionedit::data {

// A dimension whose std is below kConstantStd is constant: it is passed through
// (std 1). Others are floored at kMinStd so that near-constant dimensions
// cannot blow up when normalised.
inline constexpr double kConstantStd = 1e-6;
inline constexpr double kMinStd = 1e-2;
// The dimensions that decoding integrates over time (translation delta [0:3],
// heading change [9:15]) are floored lower: a small error there accumulates
// into the whole path, so their scale must not be flattened.
inline constexpr double kMinIntegratedStd = 1e-3;
inline constexpr int kTranslationDims = 3;

struct FeatureStats {
  std::array<double, motion::kFeatureDims> mean{};
  std::array<double, motion::kFeatureDims> std{};      // after the floor rule
  std::array<double, motion::kFeatureDims> raw_std{};  // as measured
  int64_t frames = 0;
  // Frame 0's translation slot holds (0, 0, root height), not a delta
  // (docs/motion-representation.md): with first_frame set it has statistics of
  // its own and mean/std of [0:3] are over frames >= 1 only. Statistics files
  // without them (the first version) normalise frame 0 like any other frame.
  bool first_frame = false;
  std::array<double, kTranslationDims> first_mean{}, first_std{1.0, 1.0, 1.0};

  double Mean(int frame, int d) const {
    return first_frame && frame == 0 && d < kTranslationDims ? first_mean[d] : mean[d];
  }
  double Std(int frame, int d) const {
    return first_frame && frame == 0 && d < kTranslationDims ? first_std[d] : std[d];
  }
  void Normalise(motion::Features* f) const;
  void Denormalise(motion::Features* f) const;
};
// The tensors of a statistics file (mean, std, raw_std and, with first_frame,
// first_mean, first_std), for writers that add their own.
io::TensorMap FeatureStatsTensors(const FeatureStats& stats);

// Per-channel standardisation of the Soft-DTW targets of one mode.
struct TargetStats {
  std::string mode;
  std::array<double, motion::kNumRotationChannels> mean{};
  std::array<double, motion::kNumRotationChannels> std{};  // floored like features
};
// Over the samples in `split` ("" = all); mode "raw", "divergence" or
// "debiased". With `retime_source`, of each triplet as a retime_source model
// is trained on it (RetimeSourceToTarget: targets of the retimed pair).
absl::StatusOr<TargetStats> ComputeTargetStats(const Dataset& dataset, const std::string& mode,
                                               const std::string& split, bool retime_source = false);

// The feature value of a motion farthest from the statistics, in standard
// deviations: how far outside the data the statistics were measured on (the
// training set) a motion lies, and where.
struct FeatureDeviation {
  double z = 0;    // max over frames and dimensions of |x - mean| / std
  int dim = -1;    // its dimension (motion::FeatureDimName); -1 for no frames
  int frame = -1;  // and frame
};
FeatureDeviation LargestDeviation(const FeatureStats& stats, const motion::Features& features);

// Over source and target frames of the samples in `split` ("" = all samples).
absl::StatusOr<FeatureStats> ComputeFeatureStats(const Dataset& dataset, const std::string& split);
absl::Status WriteFeatureStats(const std::string& path, const FeatureStats& stats);
absl::StatusOr<FeatureStats> ReadFeatureStats(const std::string& path);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_STATS_H_
