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

namespace motionedit::data {

// A dimension whose std is below kConstantStd is constant: it is passed through
// (std 1). Others are floored at kMinStd so that near-constant dimensions
// cannot blow up when normalised.
inline constexpr double kConstantStd = 1e-6;
inline constexpr double kMinStd = 1e-2;

struct FeatureStats {
  std::array<double, motion::kFeatureDims> mean{};
  std::array<double, motion::kFeatureDims> std{};      // after the floor rule
  std::array<double, motion::kFeatureDims> raw_std{};  // as measured
  int64_t frames = 0;

  void Normalise(motion::Features* f) const;
  void Denormalise(motion::Features* f) const;
};

// Per-channel standardisation of the Soft-DTW targets of one mode.
struct TargetStats {
  std::string mode;
  std::array<double, motion::kNumRotationChannels> mean{};
  std::array<double, motion::kNumRotationChannels> std{};  // floored like features
};
// Over the samples in `split` ("" = all); mode "raw", "divergence" or "debiased".
absl::StatusOr<TargetStats> ComputeTargetStats(const Dataset& dataset, const std::string& mode,
                                               const std::string& split);

// Over source and target frames of the samples in `split` ("" = all samples).
absl::StatusOr<FeatureStats> ComputeFeatureStats(const Dataset& dataset, const std::string& split);
absl::Status WriteFeatureStats(const std::string& path, const FeatureStats& stats);
absl::StatusOr<FeatureStats> ReadFeatureStats(const std::string& path);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_STATS_H_
