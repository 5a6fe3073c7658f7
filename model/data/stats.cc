#include "model/data/stats.h"

#include <cmath>

#include "absl/strings/str_format.h"
#include "model/motion/safetensors.h"

namespace motionedit::data {

using motion::kFeatureDims;

void FeatureStats::Normalise(motion::Features* f) const {
  for (int i = 0; i < f->num_frames; ++i) {
    float* row = f->Frame(i);
    for (int d = 0; d < kFeatureDims; ++d) row[d] = static_cast<float>((row[d] - mean[d]) / std[d]);
  }
}

void FeatureStats::Denormalise(motion::Features* f) const {
  for (int i = 0; i < f->num_frames; ++i) {
    float* row = f->Frame(i);
    for (int d = 0; d < kFeatureDims; ++d) row[d] = static_cast<float>(row[d] * std[d] + mean[d]);
  }
}

absl::StatusOr<FeatureStats> ComputeFeatureStats(const Dataset& dataset, const std::string& split) {
  std::array<double, kFeatureDims> sum{}, sq{};
  FeatureStats st;
  // Two passes (mean, then spread) for numerical stability.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < dataset.size(); ++i) {
      if (!split.empty() && dataset.info(i).split != split) continue;
      const Triplet t = dataset.Get(i);
      for (const motion::Features* f : {&t.source, &t.target})
        for (int r = 0; r < f->num_frames; ++r) {
          const float* row = f->Frame(r);
          for (int d = 0; d < kFeatureDims; ++d) {
            if (pass == 0) sum[d] += row[d];
            else sq[d] += (row[d] - st.mean[d]) * (row[d] - st.mean[d]);
          }
          if (pass == 0) ++st.frames;
        }
    }
    if (st.frames == 0)
      return absl::InvalidArgumentError(absl::StrFormat("no frames in split '%s' to compute statistics", split));
    if (pass == 0)
      for (int d = 0; d < kFeatureDims; ++d) st.mean[d] = sum[d] / st.frames;
  }
  for (int d = 0; d < kFeatureDims; ++d) {
    st.raw_std[d] = std::sqrt(sq[d] / st.frames);
    st.std[d] = st.raw_std[d] < kConstantStd ? 1.0 : std::max(st.raw_std[d], kMinStd);
  }
  return st;
}

absl::StatusOr<TargetStats> ComputeTargetStats(const Dataset& dataset, const std::string& mode,
                                               const std::string& split) {
  if (!dataset.has_softdtw()) return absl::FailedPreconditionError("the dataset has no Soft-DTW targets");
  if (mode != "raw" && mode != "divergence" && mode != "debiased")
    return absl::InvalidArgumentError(absl::StrFormat("unknown Soft-DTW target mode '%s'", mode));
  constexpr int kC = motion::kNumRotationChannels;
  TargetStats st;
  st.mode = mode;
  std::vector<std::array<double, kC>> rows;
  for (size_t i = 0; i < dataset.size(); ++i) {
    if (!split.empty() && dataset.info(i).split != split) continue;
    const Triplet t = dataset.Get(i);
    rows.push_back(mode == "raw" ? t.sdtw_raw : mode == "divergence" ? t.sdtw_divergence : t.sdtw_debiased);
  }
  if (rows.empty()) return absl::InvalidArgumentError(absl::StrFormat("no samples in split '%s'", split));
  for (const auto& r : rows)
    for (int c = 0; c < kC; ++c) st.mean[c] += r[c] / rows.size();
  for (const auto& r : rows)
    for (int c = 0; c < kC; ++c) st.std[c] += (r[c] - st.mean[c]) * (r[c] - st.mean[c]) / rows.size();
  for (int c = 0; c < kC; ++c) {
    st.std[c] = std::sqrt(st.std[c]);
    st.std[c] = st.std[c] < kConstantStd ? 1.0 : std::max(st.std[c], kMinStd);
  }
  return st;
}

absl::Status WriteFeatureStats(const std::string& path, const FeatureStats& stats) {
  motion::TensorMap t;
  auto vec = [](const std::array<double, kFeatureDims>& a) { return std::vector<double>(a.begin(), a.end()); };
  t["mean"] = motion::TensorData::FromDoubles({kFeatureDims}, vec(stats.mean));
  t["std"] = motion::TensorData::FromDoubles({kFeatureDims}, vec(stats.std));
  t["raw_std"] = motion::TensorData::FromDoubles({kFeatureDims}, vec(stats.raw_std));
  return motion::WriteSafeTensors(path, t, {{"frames", std::to_string(stats.frames)},
                                            {"min_std", absl::StrFormat("%g", kMinStd)}});
}

absl::StatusOr<FeatureStats> ReadFeatureStats(const std::string& path) {
  auto file = motion::SafeTensorsFile::Load(path);
  if (!file.ok()) return file.status();
  FeatureStats st;
  for (auto [name, dst] : {std::pair{"mean", &st.mean}, std::pair{"std", &st.std}, std::pair{"raw_std", &st.raw_std}}) {
    auto t = file->Get(name);
    if (!t.ok()) return t.status();
    auto v = (*t)->ToDoubles();
    if (!v.ok()) return v.status();
    if (v->size() != kFeatureDims)
      return absl::InvalidArgumentError(absl::StrFormat("%s: tensor '%s' must have 207 values", path, name));
    std::copy(v->begin(), v->end(), dst->begin());
  }
  for (int d = 0; d < kFeatureDims; ++d)
    if (!(st.std[d] > 0) || !std::isfinite(st.mean[d]))
      return absl::InvalidArgumentError(absl::StrFormat("%s: dimension %d has an invalid mean or std", path, d));
  auto it = file->metadata().find("frames");
  if (it != file->metadata().end()) st.frames = std::atoll(it->second.c_str());
  return st;
}

}  // namespace motionedit::data
