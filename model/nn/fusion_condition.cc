// The paper's condition encoder (§3.2): the time-anchored and joint-anchored
// transformers read the source with the text, cross-axis fusion combines
// them; the frame-wise similarity head reads the fused tokens (or the
// time-anchored ones, ablation B.1) and the joint head regresses each joint's
// Soft-DTW change from the joint-anchored tokens.
#include "model/motion/features.h"
#include "model/nn/condition_encoder.h"
#include "model/nn/encoders.h"

namespace motionedit::nn {
namespace {

class FusionCondition : public ConditionEncoder {
 public:
  FusionCondition(const ModelConfig& config, const Registrar& add) : similarity_on_time_(config.similarity_on == "time") {
    const int64_t d = config.d_model;
    time_ = Register(add, "time_anchored", TimeAnchored(config, config.time_layers));
    joint_ = Register(add, "joint_anchored", JointAnchored(config));
    fusion_ = Register(add, "fusion", CrossAxisFusion(config));
    if (config.joint_head)
      joint_head_ = Register(add, "joint_head",
                             torch::nn::Sequential(torch::nn::Linear(d, d), torch::nn::GELU(), torch::nn::Linear(d, 1)));
    if (config.similarity_head) sim_head_ = Register(add, "similarity_head", torch::nn::Linear(d, 3));
  }

  EncodedSource Encode(const torch::Tensor& source, const torch::Tensor& source_mask,
                       const torch::Tensor& text) override {
    EncodedSource e;
    auto h_time = time_(source, source_mask, text);
    auto h_joint = joint_(source, source_mask, text);
    e.tokens = fusion_(h_time, source_mask, h_joint);
    e.mask = source_mask;
    if (sim_head_) e.similarity_logits = sim_head_(similarity_on_time_ ? h_time : e.tokens);
    if (joint_head_)
      e.joint_change =
          joint_head_->forward(h_joint.narrow(1, motion::kLocalRotOffset, motion::kNumRotationChannels)).squeeze(-1);
    return e;
  }

 private:
  bool similarity_on_time_;
  TimeAnchored time_{nullptr};
  JointAnchored joint_{nullptr};
  CrossAxisFusion fusion_{nullptr};
  torch::nn::Sequential joint_head_{nullptr};
  torch::nn::Linear sim_head_{nullptr};
};

}  // namespace

std::unique_ptr<ConditionEncoder> MakeFusionCondition(const ModelConfig& config,
                                                      const ConditionEncoder::Registrar& add) {
  return std::make_unique<FusionCondition>(config, add);
}

}  // namespace motionedit::nn
