// The TMED baseline's condition: the projected text as one token, then the
// source frames through a linear frame embedding, all as DiT condition tokens.
// No auxiliary heads.
#include "model/nn/condition_encoder.h"
#include "model/nn/encoders.h"

namespace motionedit::nn {
namespace {

class TmedCondition : public ConditionEncoder {
 public:
  TmedCondition(const ModelConfig& config, const Registrar& add) {
    source_proj_ =
        Register(add, "source_proj", FrameEmbedding(config.d_model, config.relative_time, config.max_frames));
    // A config may ask for the head (its checkpoint then holds it), but TMED's
    // condition never feeds it: registered, not kept.
    if (config.similarity_head) Register(add, "similarity_head", torch::nn::Linear(config.d_model, 3));
  }

  EncodedSource Encode(const torch::Tensor& source, const torch::Tensor& source_mask,
                       const torch::Tensor& text) override {
    const int64_t b = source.size(0);
    EncodedSource e;
    e.tokens = torch::cat({text.unsqueeze(1), source_proj_(source, source_mask)}, 1);
    e.mask = torch::cat({torch::ones({b, 1}, source_mask.options()), source_mask}, 1);
    return e;
  }

 private:
  FrameEmbedding source_proj_{nullptr};
};

}  // namespace

std::unique_ptr<ConditionEncoder> MakeTmedCondition(const ModelConfig& config, const ConditionEncoder::Registrar& add) {
  return std::make_unique<TmedCondition>(config, add);
}

}  // namespace motionedit::nn
