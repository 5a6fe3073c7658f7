// The training configuration (docs/training.md): its fields, the JSON form
// read from a config file and written beside each run, and the learning-rate
// schedule it describes. Plain values; no state, thread-compatible.
#ifndef MOTIONEDIT_MODEL_TRAIN_TRAIN_CONFIG_H_
#define MOTIONEDIT_MODEL_TRAIN_TRAIN_CONFIG_H_

#include <cstdint>
#include <map>
#include <string>

#include "absl/status/statusor.h"
#include "model/nn/model_config.h"

namespace motionedit::train {

// What the learning rate does after the warm-up (JSON: "constant", "cosine").
enum class LrSchedule {
  kConstant,  // lr to the end
  kCosine,    // a half cosine from lr at step warmup_steps to lr_final at step `steps`
};

struct TrainConfig {
  nn::ModelConfig model;      // "model": a model config object or a preset name
  std::string dataset;        // dataset directory
  int batch_size = 32;
  int64_t steps = 1000;       // optimizer steps in total
  int64_t epochs = 0;         // > 0: also stop after this many epochs
  // > 0: the run ends after this step, with the learning-rate schedule still
  // that of `steps` (a recipe's run that was stopped early; docs/training.md).
  int64_t stop_after = 0;
  double lr = 1e-4;
  double weight_decay = 0.0;
  double grad_clip = 1.0;     // max global grad norm; <= 0 = off
  double ema = 0.0;           // EMA decay (e.g. 0.999); 0 = off
  int64_t checkpoint_every = 100;
  int64_t log_every = 10;
  uint64_t seed = 1;
  int threads = 0;            // LibTorch intra-op threads; 0 = automatic (1 on the CPU)
  std::string device = "cpu"; // "cpu" or "cuda"
  double drop_source = 0.05, drop_text = 0.05, drop_both = 0.15;
  // Length-bucketed batches: each epoch's shuffled order is cut into windows
  // of kBucketWindow batches (trainer.h), each window sorted by length and
  // cut into batches, and the batches shuffled; batches never cross an epoch
  // (the last may be smaller). Less padding, same samples per epoch.
  bool bucket_by_length = false;
  // A checkpoint folder whose weights a new run starts from (fine-tuning, a
  // run moved to a new dataset) instead of random ones; the model's tensors
  // must match it by name and shape. "" = random. Ignored on resume (the
  // saved state holds the weights). The optimizer starts afresh.
  std::string init_from;
  // Learning rate warm-up: linear from lr/warmup_steps at step 1 to lr at
  // step warmup_steps, then lr_schedule. 0 = no warm-up.
  int64_t warmup_steps = 0;
  // After the warm-up; for kCosine a changed `steps` reshapes the rest of
  // the curve.
  LrSchedule lr_schedule = LrSchedule::kConstant;
  double lr_final = 0.0;  // cosine: the lr of the last step (< lr)
  // Probability of leaving out each word of a training instruction
  // (DropWords, word_dropout.h); 0 = off. Evaluation never drops words.
  double word_dropout = 0.0;
  // Oversampling by edit family: each train triplet of family F appears
  // family_repeat[F] times in every epoch (>= 1; families not named: once).
  // Every named family must have train triplets. Empty = off.
  std::map<std::string, int> family_repeat;
  // Learning-rate multipliers by parameter-name prefix (checkpoint names,
  // e.g. "word_attn."): a parameter whose name starts with a prefix learns at
  // lr times its value (the longest matching prefix wins; > 0), every other
  // parameter at lr. For new tensors in a fine-tune (init_from), whose start
  // is far from where they need to go. Empty = one rate for all.
  std::map<std::string, double> lr_scale;
  // Weight of the root-translation channels [0:3] in L_diff (not in the
  // paper; docs/training.md): their squared errors count this many times,
  // every other channel once, over the same denominator. 1 = the plain MSE.
  double root_weight = 1.0;
  // Weight of the heading-change channels [9:15] in L_diff, alike (not in
  // the paper; docs/training.md): decoding sums them too, into the heading.
  double heading_weight = 1.0;
  // Weight of the summed-heading loss L_heading (not in the paper;
  // docs/training.md): the per-frame heading changes of the x0 estimate and
  // of the target, turned into angles and summed over time, must agree, as
  // L_traj asks of the translation. 0 = off.
  double lambda_heading = 0.0;
  // Weight of the velocity loss L_vel (not in the paper; docs/training.md):
  // the frame-to-frame change of the x0 estimate's body channels [15:207]
  // (local rotations and joint positions, standardised) must match the
  // target's, so a swing the edit stops, or a pace it changes, counts by
  // its size rather than by its small share of L_diff. 0 = off.
  double lambda_velocity = 0.0;
  // Edit weight (not in the paper; docs/training.md): L_diff's squared
  // errors on the elements (frame x channel) where the target differs from
  // the source on the target's time axis by more than `edit_threshold`
  // (standardised units) count `edit_weight` times, on top of root_weight,
  // over the same denominator. It gives the few elements an edit changes the
  // weight that the many it keeps would otherwise outvote. 1 = off; anything
  // else needs model.retime_source (the source on the target's frames).
  double edit_weight = 1.0;
  double edit_threshold = 0.25;
};

// The learning rate of optimizer step `step` (1-based) under `config`.
double ScheduledLearningRate(const TrainConfig& config, int64_t step);

// Parses the JSON text; relative "dataset", "init_from" and model text paths
// are resolved against base_dir (when not empty). Unknown keys, wrong value
// types and out-of-range values are errors naming the key.
absl::StatusOr<TrainConfig> ParseTrainConfig(const std::string& json_text, const std::string& base_dir = "");
absl::StatusOr<TrainConfig> LoadTrainConfig(const std::string& path);
// The JSON form ParseTrainConfig reads back to the same config.
std::string TrainConfigToJson(const TrainConfig& config);

}  // namespace motionedit::train

#endif  // MOTIONEDIT_MODEL_TRAIN_TRAIN_CONFIG_H_
