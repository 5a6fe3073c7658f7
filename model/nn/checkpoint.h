// Checkpoints: a directory with config.json (the ModelConfig), model.safetensors
// (every trainable tensor by its module path, F32) and stats.safetensors (the
// feature normalisation statistics and, when trained with the joint head, the
// Soft-DTW target standardisation). Readable from Python with the safetensors
// package; loadable without the training code. The learned text encoder's
// frozen word table is copied in as vocab.safetensors and config.json names
// it by a relative path (text.path, resolved against the folder on load), so a
// checkpoint folder is self-contained; CLIP weights are not copied (text.path
// names their folder).
//
// Functions are thread-safe; the returned model is owned by the caller.
#ifndef MOTIONEDIT_MODEL_NN_CHECKPOINT_H_
#define MOTIONEDIT_MODEL_NN_CHECKPOINT_H_

#include <map>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "model/data/stats.h"
#include "model/nn/edit_model.h"

namespace motionedit::nn {

inline constexpr char kVocabularyFile[] = "vocab.safetensors";

struct Checkpoint {
  ModelConfig config;
  EditModel model{nullptr};
  data::FeatureStats stats;
  std::optional<data::TargetStats> target_stats;
  std::map<std::string, std::string> metadata;  // e.g. training step, dataset
};

// Writes atomically (temporary directory, then rename over `dir`).
absl::Status SaveCheckpoint(const std::string& dir, EditModel& model, const data::FeatureStats& stats,
                            const data::TargetStats* target_stats,
                            const std::map<std::string, std::string>& metadata = {});

// Builds the model from config.json and loads every tensor; a missing, extra or
// mis-shaped tensor is an error naming it. The model is moved to `device` and
// put in eval mode.
absl::StatusOr<Checkpoint> LoadCheckpoint(const std::string& dir, const torch::Device& device = torch::kCPU);

// As LoadCheckpoint, with the text encoder supplied (tests).
absl::StatusOr<Checkpoint> LoadCheckpoint(const std::string& dir, std::shared_ptr<text::TextEncoderImpl> text,
                                          const torch::Device& device = torch::kCPU);

// The tensors SaveCheckpoint writes for a model (name -> tensor).
std::map<std::string, torch::Tensor> CheckpointTensors(EditModel& model);

}  // namespace motionedit::nn

#endif  // MOTIONEDIT_MODEL_NN_CHECKPOINT_H_
