#include "model/data/stats.h"

#include <cmath>

#include "absl/strings/str_format.h"
#include "model/data/retime_source.h"
#include "model/io/safetensors.h"

namespace motionedit::data {

using motion::kFeatureDims;

void FeatureStats::Normalise(motion::Features* f) const {
  for (int i = 0; i < f->num_frames; ++i) {
    float* row = f->Frame(i);
    for (int d = 0; d < kFeatureDims; ++d) row[d] = static_cast<float>((row[d] - Mean(i, d)) / Std(i, d));
  }
}

FeatureDeviation LargestDeviation(const FeatureStats& stats, const motion::Features& features) {
  FeatureDeviation out;
  for (int i = 0; i < features.num_frames; ++i) {
    const float* row = features.Frame(i);
    for (int d = 0; d < kFeatureDims; ++d) {
      const double z = std::fabs((row[d] - stats.Mean(i, d)) / stats.Std(i, d));
      if (z > out.z || out.dim < 0) out = {z, d, i};
    }
  }
  return out;
}

void FeatureStats::Denormalise(motion::Features* f) const {
  for (int i = 0; i < f->num_frames; ++i) {
    float* row = f->Frame(i);
    for (int d = 0; d < kFeatureDims; ++d) row[d] = static_cast<float>(row[d] * Std(i, d) + Mean(i, d));
  }
}

absl::StatusOr<FeatureStats> ComputeFeatureStats(const Dataset& dataset, const std::string& split) {
  std::array<double, kFeatureDims> sum{}, sq{};
  std::array<double, kTranslationDims> first_sum{}, first_sq{};
  int64_t sequences = 0;
  FeatureStats st;
  st.first_frame = true;
  // Two passes (mean, then spread) for numerical stability.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < dataset.size(); ++i) {
      if (!split.empty() && dataset.info(i).split != split) continue;
      const Triplet t = dataset.Get(i);
      for (const motion::Features* f : {&t.source, &t.target}) {
        if (f->num_frames == 0) continue;
        const float* first = f->Frame(0);
        for (int d = 0; d < kTranslationDims; ++d) {
          if (pass == 0) first_sum[d] += first[d];
          else first_sq[d] += (first[d] - st.first_mean[d]) * (first[d] - st.first_mean[d]);
        }
        if (pass == 0) ++sequences;
        for (int r = 0; r < f->num_frames; ++r) {
          const float* row = f->Frame(r);
          for (int d = r == 0 ? kTranslationDims : 0; d < kFeatureDims; ++d) {
            if (pass == 0) sum[d] += row[d];
            else sq[d] += (row[d] - st.mean[d]) * (row[d] - st.mean[d]);
          }
          if (pass == 0) ++st.frames;
        }
      }
    }
    if (st.frames == 0)
      return absl::InvalidArgumentError(absl::StrFormat("no frames in split '%s' to compute statistics", split));
    if (pass == 0) {
      for (int d = 0; d < kFeatureDims; ++d) st.mean[d] = sum[d] / (d < kTranslationDims ? st.frames - sequences : st.frames);
      for (int d = 0; d < kTranslationDims; ++d) st.first_mean[d] = first_sum[d] / sequences;
    }
  }
  auto floor = [](double raw, double min) { return raw < kConstantStd ? 1.0 : std::max(raw, min); };
  for (int d = 0; d < kFeatureDims; ++d) {
    const bool translation = d < kTranslationDims;
    const int64_t n = translation ? st.frames - sequences : st.frames;
    st.raw_std[d] = n > 0 ? std::sqrt(sq[d] / n) : 0.0;
    const bool integrated = translation || (d >= motion::kHeadingDeltaOffset && d < motion::kHeadingDeltaOffset + 6);
    st.std[d] = floor(st.raw_std[d], integrated ? kMinIntegratedStd : kMinStd);
  }
  for (int d = 0; d < kTranslationDims; ++d)
    st.first_std[d] = floor(std::sqrt(first_sq[d] / sequences), kMinStd);
  return st;
}

absl::StatusOr<TargetStats> ComputeTargetStats(const Dataset& dataset, const std::string& mode,
                                               const std::string& split, bool retime_source) {
  if (!dataset.has_softdtw()) return absl::FailedPreconditionError("the dataset has no Soft-DTW targets");
  if (mode != "raw" && mode != "divergence" && mode != "debiased")
    return absl::InvalidArgumentError(absl::StrFormat("unknown Soft-DTW target mode '%s'", mode));
  constexpr int kC = motion::kNumRotationChannels;
  TargetStats st;
  st.mode = mode;
  std::vector<std::array<double, kC>> rows;
  for (size_t i = 0; i < dataset.size(); ++i) {
    if (!split.empty() && dataset.info(i).split != split) continue;
    Triplet t = dataset.Get(i);
    // The targets of the pair the model is trained on (retime_source.h).
    if (retime_source)
      if (absl::Status s = RetimeSourceToTarget(t, dataset.meta().softdtw_gamma); !s.ok()) return s;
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

io::TensorMap FeatureStatsTensors(const FeatureStats& stats) {
  io::TensorMap t;
  auto vec = [](const auto& a) { return std::vector<double>(a.begin(), a.end()); };
  t["mean"] = io::TensorData::FromDoubles({kFeatureDims}, vec(stats.mean));
  t["std"] = io::TensorData::FromDoubles({kFeatureDims}, vec(stats.std));
  t["raw_std"] = io::TensorData::FromDoubles({kFeatureDims}, vec(stats.raw_std));
  if (stats.first_frame) {
    t["first_mean"] = io::TensorData::FromDoubles({kTranslationDims}, vec(stats.first_mean));
    t["first_std"] = io::TensorData::FromDoubles({kTranslationDims}, vec(stats.first_std));
  }
  return t;
}

absl::Status WriteFeatureStats(const std::string& path, const FeatureStats& stats) {
  return io::WriteSafeTensors(path, FeatureStatsTensors(stats),
                                  {{"frames", std::to_string(stats.frames)}, {"min_std", absl::StrFormat("%g", kMinStd)}});
}

namespace {

// Copies the named tensor of `file` into `dst`, which must match its size.
template <size_t N>
absl::Status ReadVector(const io::SafeTensorsFile& file, const std::string& path, const char* name,
                        std::array<double, N>* dst) {
  auto t = file.Get(name);
  if (!t.ok()) return t.status();
  auto v = (*t)->ToDoubles();
  if (!v.ok()) return v.status();
  if (v->size() != N) return absl::InvalidArgumentError(absl::StrFormat("%s: tensor '%s' must have %d values", path, name, N));
  std::copy(v->begin(), v->end(), dst->begin());
  return absl::OkStatus();
}

// Every std positive and every mean finite.
template <size_t N>
absl::Status CheckMeanStd(const std::array<double, N>& mean, const std::array<double, N>& std, const std::string& path,
                          const char* what) {
  for (size_t d = 0; d < N; ++d)
    if (!(std[d] > 0) || !std::isfinite(mean[d]))
      return absl::InvalidArgumentError(absl::StrFormat("%s: %s %d has an invalid mean or std", path, what, d));
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<FeatureStats> ReadFeatureStats(const std::string& path) {
  auto file = io::SafeTensorsFile::Load(path);
  if (!file.ok()) return file.status();
  FeatureStats st;
  for (auto [name, dst] : {std::pair{"mean", &st.mean}, std::pair{"std", &st.std}, std::pair{"raw_std", &st.raw_std}})
    if (absl::Status s = ReadVector(*file, path, name, dst); !s.ok()) return s;
  if (absl::Status s = CheckMeanStd(st.mean, st.std, path, "dimension"); !s.ok()) return s;
  const bool has_mean = file->Get("first_mean").ok(), has_std = file->Get("first_std").ok();
  if (has_mean != has_std)
    return absl::InvalidArgumentError(absl::StrFormat("%s: first_mean and first_std go together", path));
  if (has_mean) {
    for (auto [name, dst] : {std::pair{"first_mean", &st.first_mean}, std::pair{"first_std", &st.first_std}})
      if (absl::Status s = ReadVector(*file, path, name, dst); !s.ok()) return s;
    if (absl::Status s = CheckMeanStd(st.first_mean, st.first_std, path, "first-frame dimension"); !s.ok()) return s;
    st.first_frame = true;
  }
  auto it = file->metadata().find("frames");
  if (it != file->metadata().end()) st.frames = std::atoll(it->second.c_str());
  return st;
}

}  // namespace motionedit::data
