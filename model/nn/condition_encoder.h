// The condition encoder f(S, c) of the edit model, one implementation per
// architecture and file: fusion_condition.cc (the paper: joint- and
// time-anchored transformers + cross-axis fusion), simmotionedit_condition.cc
// (one condition transformer + frame similarity) and tmed_condition.cc (text +
// a linear source projection as DiT tokens). MakeConditionEncoder is the one
// place that knows the three.
//
// An encoder's modules belong to the EditModel: it registers them on the
// model, under the names the checkpoints use ("time_anchored",
// "joint_anchored", "fusion", "joint_head", "condition_transformer",
// "source_proj", "similarity_head"), through the Registrar it is given, and
// keeps typed handles to them. Not thread-safe: one forward at a time, as the
// model that owns its modules.
#ifndef MOTIONEDIT_MODEL_NN_CONDITION_ENCODER_H_
#define MOTIONEDIT_MODEL_NN_CONDITION_ENCODER_H_

#include <functional>
#include <memory>
#include <string>

#include <torch/torch.h>

#include "model/nn/model_config.h"

namespace motionedit::nn {

// The source as condition tokens, before the null-source replacement and the
// condition-type embedding (the model adds both).
struct EncodedSource {
  torch::Tensor tokens;             // [B, Lc, D]
  torch::Tensor mask;               // [B, Lc] bool, true = valid
  torch::Tensor similarity_logits;  // [B, Ns, 3] or undefined (no similarity head)
  torch::Tensor joint_change;       // [B, 126] or undefined (no joint head)
};

class ConditionEncoder {
 public:
  // Registers `module` on the owning model under `name`; returns it.
  using Registrar = std::function<std::shared_ptr<torch::nn::Module>(const std::string& name,
                                                                     std::shared_ptr<torch::nn::Module> module)>;

  virtual ~ConditionEncoder() = default;
  // source [B, Ns, 207] normalised, source_mask [B, Ns], text [B, D] (the
  // projected text vector).
  virtual EncodedSource Encode(const torch::Tensor& source, const torch::Tensor& source_mask,
                               const torch::Tensor& text) = 0;
};

// The encoder of config.architecture, its modules registered through `add`
// (in the order the checkpoints hold them).
std::unique_ptr<ConditionEncoder> MakeConditionEncoder(const ModelConfig& config,
                                                       const ConditionEncoder::Registrar& add);

// The three implementations (one file each).
std::unique_ptr<ConditionEncoder> MakeFusionCondition(const ModelConfig& config,
                                                      const ConditionEncoder::Registrar& add);
std::unique_ptr<ConditionEncoder> MakeSimMotionEditCondition(const ModelConfig& config,
                                                             const ConditionEncoder::Registrar& add);
std::unique_ptr<ConditionEncoder> MakeTmedCondition(const ModelConfig& config, const ConditionEncoder::Registrar& add);

// Registers `holder`'s module through `add` and returns the holder.
template <typename Holder>
Holder Register(const ConditionEncoder::Registrar& add, const std::string& name, Holder holder) {
  add(name, holder.ptr());
  return holder;
}

}  // namespace motionedit::nn

#endif  // MOTIONEDIT_MODEL_NN_CONDITION_ENCODER_H_
