// The condition encoders f(S, c) of the three architectures:
//   fusion (the paper): TimeAnchored (frames + text token) and JointAnchored
//     (207 channel tokens + text token) transformers, fused by CrossAxisFusion
//     (Q = h_time, K = V = h_joint);
//   simmotionedit: a condition transformer over [text | source frames]
//     (TimeAnchored with cond_layers);
//   tmed: a linear projection of the source frames (text joins in the DiT).
// All take normalised source features [B, N, 207] with a frame mask [B, N] and
// the text vector already projected to the model width [B, D].
// Owned by EditModel; not thread-safe per instance.
#ifndef MOTIONEDIT_MODEL_NN_ENCODERS_H_
#define MOTIONEDIT_MODEL_NN_ENCODERS_H_

#include <torch/torch.h>

#include "model/nn/layers.h"
#include "model/nn/model_config.h"

namespace motionedit::nn {

// Frame tokens: Linear(207 -> D) + sinusoidal position.
class FrameEmbeddingImpl : public torch::nn::Module {
 public:
  explicit FrameEmbeddingImpl(int64_t dim);
  torch::Tensor forward(const torch::Tensor& frames);

 private:
  int64_t dim_;
  torch::nn::Linear proj_{nullptr};
};
TORCH_MODULE(FrameEmbedding);

// Frame tokens + a text token through `layers` encoder layers. The fusion
// architecture's time-anchored transformer (layers = time_layers) and, with
// layers = cond_layers, SimMotionEdit's condition transformer over
// [text | source frames] — the same module.
class TimeAnchoredImpl : public torch::nn::Module {
 public:
  TimeAnchoredImpl(const ModelConfig& c, int layers);
  // -> h_time [B, N, D] (the text token's output is dropped).
  torch::Tensor forward(const torch::Tensor& source, const torch::Tensor& mask, const torch::Tensor& text);

 private:
  FrameEmbedding embed_{nullptr};
  torch::Tensor text_type_;
  EncoderStack stack_{nullptr};
};
TORCH_MODULE(TimeAnchored);

// Each of the K = 207 feature channels is a token: its time series, zero-padded
// to max_frames, through a masked linear projection (padding contributes
// nothing; the projection is scaled by sqrt(max_frames / N) so that short and
// long clips give tokens of similar magnitude), plus a learned channel-identity
// embedding; a text token joins them.
class JointAnchoredImpl : public torch::nn::Module {
 public:
  explicit JointAnchoredImpl(const ModelConfig& c);
  // -> h_joint [B, 207, D].
  torch::Tensor forward(const torch::Tensor& source, const torch::Tensor& mask, const torch::Tensor& text);

 private:
  int64_t max_frames_;
  torch::nn::Linear proj_{nullptr};
  torch::Tensor channel_id_, text_type_;
  EncoderStack stack_{nullptr};
};
TORCH_MODULE(JointAnchored);

// One multi-head cross-attention (Q = h_time, K = V = h_joint) with residual and
// norm; with fusion_layers > 1, the larger ablation block: alternating temporal
// self-attention and cross-attention blocks.
class CrossAxisFusionImpl : public torch::nn::Module {
 public:
  explicit CrossAxisFusionImpl(const ModelConfig& c);
  torch::Tensor forward(torch::Tensor h_time, const torch::Tensor& time_mask, const torch::Tensor& h_joint);

 private:
  torch::nn::ModuleList self_, cross_;
};
TORCH_MODULE(CrossAxisFusion);


}  // namespace motionedit::nn

#endif  // MOTIONEDIT_MODEL_NN_ENCODERS_H_
