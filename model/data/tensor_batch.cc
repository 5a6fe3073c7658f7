#include "model/data/tensor_batch.h"

#include <algorithm>

#include "absl/strings/match.h"
#include "absl/strings/str_format.h"
#include "model/data/edits.h"
#include "model/data/retime_source.h"
#include "model/motion/skeleton.h"

namespace motionedit::data {
namespace {

// Copies normalised features into rows [b, 0:n) of a padded tensor.
void Fill(const motion::Features& f, const FeatureStats& st, int64_t b, torch::Tensor& out,
          torch::Tensor& mask) {
  auto acc = out.accessor<float, 3>();
  auto m = mask.accessor<bool, 2>();
  for (int i = 0; i < f.num_frames; ++i) {
    const float* row = f.Frame(i);
    for (int d = 0; d < motion::kFeatureDims; ++d)
      acc[b][i][d] = static_cast<float>((row[d] - st.Mean(i, d)) / st.Std(i, d));
    m[b][i] = true;
  }
}

}  // namespace

int ChangedSide(const std::array<uint8_t, motion::kNumJoints>& changed_joints) {
  bool left = false, right = false;
  for (int j = 0; j < motion::kNumJoints; ++j) {
    if (!changed_joints[j]) continue;
    const absl::string_view name = motion::kJointNames[j];
    left = left || absl::StartsWith(name, "left_");
    right = right || absl::StartsWith(name, "right_");
  }
  return left == right ? -1 : left ? 0 : 1;
}

absl::StatusOr<Batch> Collate(const std::vector<const Triplet*>& triplets, const BatchOptions& options) {
  if (triplets.empty()) return absl::InvalidArgumentError("cannot collate an empty batch");
  if (!options.feature_stats) return absl::InvalidArgumentError("Collate needs feature statistics");
  const int64_t b = static_cast<int64_t>(triplets.size());
  int64_t ns = 0, nt = 0;
  for (const Triplet* t : triplets) {
    ns = std::max<int64_t>(ns, t->source.num_frames);
    nt = std::max<int64_t>(nt, t->target.num_frames);
  }
  Batch batch;
  batch.source = torch::zeros({b, ns, motion::kFeatureDims});
  batch.target = torch::zeros({b, nt, motion::kFeatureDims});
  batch.source_mask = torch::zeros({b, ns}, torch::kBool);
  batch.target_mask = torch::zeros({b, nt}, torch::kBool);
  const bool labels = std::all_of(triplets.begin(), triplets.end(), [](const Triplet* t) { return t->has_labels; });
  const bool sdtw = std::all_of(triplets.begin(), triplets.end(), [](const Triplet* t) { return t->has_softdtw; });
  if (labels) {
    batch.changed_joints = torch::zeros({b, motion::kNumJoints});
    batch.similarity = torch::full({b, ns}, -1, torch::kLong);
  }
  if (sdtw) batch.sdtw = torch::zeros({b, motion::kNumRotationChannels});
  batch.families = torch::full({b}, -1, torch::kLong);
  batch.sides = torch::full({b}, -1, torch::kLong);
  batch.tempo = torch::zeros({b});
  for (int64_t k = 0; k < b; ++k) {
    const Triplet& t = *triplets[k];
    const int before = t.source_frames_before_retime > 0 ? t.source_frames_before_retime : t.source.num_frames;
    batch.tempo.accessor<float, 1>()[k] = static_cast<float>(TempoLogRatio(before, t.target.num_frames));
    Fill(t.source, *options.feature_stats, k, batch.source, batch.source_mask);
    Fill(t.target, *options.feature_stats, k, batch.target, batch.target_mask);
    batch.instructions.push_back(t.info.instruction);
    if (auto f = EditFamilyIndex(t.info.family); f.ok()) batch.families.accessor<int64_t, 1>()[k] = *f;
    if (labels) {
      auto cj = batch.changed_joints.accessor<float, 2>();
      for (int j = 0; j < motion::kNumJoints; ++j) cj[k][j] = t.changed_joints[j];
      batch.sides.accessor<int64_t, 1>()[k] = ChangedSide(t.changed_joints);
      auto sim = batch.similarity.accessor<int64_t, 2>();
      for (int i = 0; i < t.source.num_frames; ++i) sim[k][i] = t.frame_similarity[i];
    }
    if (sdtw) {
      const auto& values = options.mode == softdtw::TargetMode::kRaw ? t.sdtw_raw
                         : options.mode == softdtw::TargetMode::kDivergence ? t.sdtw_divergence
                                                                            : t.sdtw_debiased;
      auto acc = batch.sdtw.accessor<float, 2>();
      for (int c = 0; c < motion::kNumRotationChannels; ++c) {
        double v = values[c];
        if (options.target_stats) v = (v - options.target_stats->mean[c]) / options.target_stats->std[c];
        acc[k][c] = static_cast<float>(v);
      }
    }
  }
  return batch;
}

}  // namespace motionedit::data
