// The SimMotionEdit baseline's condition encoder: one condition transformer
// over the source frames with the text (the time-anchored transformer's
// structure), and the frame-wise similarity head on its tokens.
#include "model/nn/condition_encoder.h"
#include "model/nn/encoders.h"

namespace motionedit::nn {
namespace {

class SimMotionEditCondition : public ConditionEncoder {
 public:
  SimMotionEditCondition(const ModelConfig& config, const Registrar& add) {
    cond_tf_ = Register(add, "condition_transformer", TimeAnchored(config, config.cond_layers));
    if (config.similarity_head) sim_head_ = Register(add, "similarity_head", torch::nn::Linear(config.d_model, 3));
  }

  EncodedSource Encode(const torch::Tensor& source, const torch::Tensor& source_mask,
                       const torch::Tensor& text) override {
    EncodedSource e;
    e.tokens = cond_tf_(source, source_mask, text);
    e.mask = source_mask;
    if (sim_head_) e.similarity_logits = sim_head_(e.tokens);
    return e;
  }

 private:
  TimeAnchored cond_tf_{nullptr};
  torch::nn::Linear sim_head_{nullptr};
};

}  // namespace

std::unique_ptr<ConditionEncoder> MakeSimMotionEditCondition(const ModelConfig& config,
                                                             const ConditionEncoder::Registrar& add) {
  return std::make_unique<SimMotionEditCondition>(config, add);
}

}  // namespace motionedit::nn
