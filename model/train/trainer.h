// Training of the edit model (docs/training.md): a JSON training config, the
// deterministic data order and per-step randomness, AdamW with gradient
// clipping and optional EMA, JSON-lines logging, atomic checkpoints with the
// optimizer and trainer state, and resume.
//
// Determinism: epoch e visits a permutation of the train split derived from
// (seed, e); step s draws its timesteps, noise and condition dropout from a
// generator seeded with Mix(seed, s) and seeds torch's global generator (layer
// dropout) with the same value, so a resumed run repeats the uninterrupted
// one. A Trainer is not thread-safe; it owns its model and optimizer.
#ifndef MOTIONEDIT_MODEL_TRAIN_TRAINER_H_
#define MOTIONEDIT_MODEL_TRAIN_TRAINER_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "model/data/dataset.h"
#include "model/data/stats.h"
#include "model/data/tensor_batch.h"
#include "model/diffusion/schedule.h"
#include "model/nn/edit_model.h"
#include "model/nn/model_config.h"
#include "model/train/train_config.h"

namespace motionedit::train {

// Batches per length-sorted window (TrainConfig::bucket_by_length).
inline constexpr int kBucketWindow = 16;

// The loss of one batch, with each term (undefined tensors for absent terms).
struct LossTerms {
  torch::Tensor total, diffusion, similarity, aux, trajectory, heading, velocity, text_joints, text_family, text_side, length;
};

// What one logged step reports (also one JSON line of train_log.jsonl).
struct StepLog {
  int64_t step = 0, epoch = 0;
  double loss = 0, diffusion = 0, similarity = -1, aux = -1, trajectory = -1, heading = -1, velocity = -1,
         text_joints = -1, text_family = -1, text_side = -1, length = -1;  // -1: term absent
  double lr = 0, samples_per_s = 0, elapsed_s = 0;
};
std::string StepLogToJson(const StepLog& log);

struct TrainerOptions {
  std::string out_dir;   // required: checkpoints, state and logs
  bool resume = false;   // continue from OUT/latest when present
  // Text encoder to use instead of the config's (tests); null = from config.
  std::shared_ptr<text::TextEncoderImpl> text_encoder;
  // Called after every step with that step's values (tests, tools).
  std::function<void(const StepLog&)> on_step;
  // Polled after every step (may be null); when it returns true, Run saves a
  // checkpoint at that step and returns kCancelled, so that a run stopped by
  // SIGINT/SIGTERM loses nothing and `--resume` continues it exactly.
  std::function<bool()> stop_requested;
};

inline uint64_t MixSeed(uint64_t seed, uint64_t index) {
  uint64_t x = seed ^ (index * 0x9e3779b97f4a7c15ULL + 0x632be59bd9b4e019ULL);
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

class Trainer {
 public:
  // Loads the dataset, computes the statistics, builds the model and
  // optimizer; with options.resume restores the last saved state.
  static absl::StatusOr<std::unique_ptr<Trainer>> Create(const TrainConfig& config, const TrainerOptions& options);
  ~Trainer();

  // Trains until config.steps (config.stop_after when set, or epochs),
  // checkpointing every checkpoint_every steps and at the end. When options.stop_requested
  // fires: checkpoints the current step and returns kCancelled.
  absl::Status Run();
  // Writes OUT/loss.png (the loss terms of every logged step); Run calls it at the end.
  absl::Status PlotHistory() const;
  // Trains until `until_step` (<= config.steps) without the final checkpoint
  // (only the periodic ones): a run that stops there behaves like one killed.
  // Returns early, OK, when options.stop_requested fires.
  absl::Status RunUntil(int64_t until_step);
  // One optimizer step on the next batch.
  absl::StatusOr<StepLog> Step();
  // Writes OUT/checkpoint and a new trainer state; atomic.
  absl::Status Save();

  // The loss of a batch with the randomness of `step_seed` (training mode).
  absl::StatusOr<LossTerms> ComputeLoss(const data::Batch& batch, uint64_t step_seed);
  // The next batch in data order (advances the position).
  absl::StatusOr<data::Batch> NextBatch();

  int64_t step() const { return step_; }
  int64_t epoch() const { return epoch_; }
  nn::EditModel& model() { return model_; }
  const TrainConfig& config() const { return config_; }
  const data::FeatureStats& feature_stats() const { return stats_; }
  const std::vector<StepLog>& history() const { return history_; }

 private:
  Trainer() = default;
  absl::Status Restore();
  // Copies the weights of the checkpoint in `dir` into the model.
  absl::Status InitFrom(const std::string& dir);
  std::vector<size_t> EpochOrder(int64_t epoch) const;
  // Repeats train_'s entries per config_.family_repeat.
  absl::Status RepeatFamilies();
  void UpdateEma();

  TrainConfig config_;
  TrainerOptions options_;
  torch::Device device_{torch::kCPU};
  std::unique_ptr<data::Dataset> dataset_;
  std::vector<size_t> train_;  // the train split, each triplet repeated per family_repeat
  data::FeatureStats stats_;
  std::unique_ptr<data::TargetStats> target_stats_;
  softdtw::TargetMode mode_ = softdtw::TargetMode::kDivergence;
  diffusion::Prediction prediction_ = diffusion::Prediction::kEpsilon;
  std::shared_ptr<const diffusion::Schedule> schedule_;
  // De-standardisation of the translation channels [0:3] (3 values each) on
  // frame 0 and on frames >= 1 (the trajectory loss).
  torch::Tensor root_mean_first_, root_std_first_, root_mean_, root_std_;
  // De-standardisation of the heading-change channels [9:15] (the summed-heading loss).
  torch::Tensor heading_mean_, heading_std_;
  // L_diff's channel weights [207] (config.root_weight on [0:3],
  // config.heading_weight on [9:15]); undefined when both are 1 (the plain MSE).
  torch::Tensor diffusion_weight_;
  torch::Tensor RootTranslation(const torch::Tensor& normalised) const;  // [B, N, 207] -> [B, N, 3] raw
  torch::Tensor HeadingChange(const torch::Tensor& normalised) const;    // [B, N, 207] -> [B, N, 1] radians
  nn::EditModel model_{nullptr};
  std::vector<torch::Tensor> params_;  // trainable parameters (optimizer order)
  std::vector<std::string> param_names_;
  std::vector<torch::Tensor> ema_;     // EMA copies (when config.ema > 0)
  std::unique_ptr<torch::optim::AdamW> optimizer_;
  std::vector<double> group_scale_;  // each optimizer group's lr multiplier (config.lr_scale; group 0: 1)
  int64_t step_ = 0, epoch_ = 0, position_ = 0;
  std::vector<size_t> order_;          // the current epoch's permutation
  std::vector<StepLog> history_;
  int64_t steps_this_run_ = 0, saved_step_ = -1;
  bool stopped_ = false;  // RunUntil returned because stop_requested fired
  double elapsed_before_ = 0;          // seconds trained before this process
  std::chrono::steady_clock::time_point start_;
};

}  // namespace motionedit::train

#endif  // MOTIONEDIT_MODEL_TRAIN_TRAINER_H_
