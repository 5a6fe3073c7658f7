// Collates dataset triplets into padded LibTorch tensors for training and
// evaluation: normalised features with key-padding masks (source and target
// lengths may differ), standardised Soft-DTW targets, ground-truth masks.
// Pure functions; thread-safe. Tensors are CPU, owned by the returned Batch.
#ifndef MOTIONEDIT_MODEL_DATA_TENSOR_BATCH_H_
#define MOTIONEDIT_MODEL_DATA_TENSOR_BATCH_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "absl/status/statusor.h"
#include "model/data/dataset.h"
#include "model/data/stats.h"
#include "model/softdtw/target_mode.h"

namespace motionedit::data {

struct Batch {
  torch::Tensor source;          // [B, Ns, 207] float32, normalised, zero padding
  torch::Tensor source_mask;     // [B, Ns] bool, true = real frame
  torch::Tensor target;          // [B, Nt, 207]
  torch::Tensor target_mask;     // [B, Nt]
  torch::Tensor sdtw;            // [B, 126] float32, standardised (empty if absent)
  torch::Tensor changed_joints;  // [B, 22] float32 (empty if absent)
  torch::Tensor similarity;      // [B, Ns] int64 classes, -1 on padding (empty if absent)
  torch::Tensor families;         // [B] int64: the edit family's index in AllEditFamilies(), -1 unknown
  torch::Tensor sides;            // [B] int64: ChangedSide of the triplet, -1 also when unlabelled
  // [B] float32: log(source frames / target frames), the source's frames
  // counted before retiming (Triplet::source_frames_before_retime); 0 = same length.
  torch::Tensor tempo;
  std::vector<std::string> instructions;
};

struct BatchOptions {
  const FeatureStats* feature_stats = nullptr;   // required
  const TargetStats* target_stats = nullptr;     // standardises sdtw when set
  softdtw::TargetMode mode = softdtw::TargetMode::kDivergence;
};

// The body side an edit changes alone: 0 when only left_* limb joints (and
// no right_* one) change, 1 for the right likewise, -1 when both sides, or
// neither, change (a squat, a turn, a lean). Joint sides follow kJointNames.
int ChangedSide(const std::array<uint8_t, motion::kNumJoints>& changed_joints);

absl::StatusOr<Batch> Collate(const std::vector<const Triplet*>& triplets, const BatchOptions& options);

}  // namespace motionedit::data

#endif  // MOTIONEDIT_MODEL_DATA_TENSOR_BATCH_H_
