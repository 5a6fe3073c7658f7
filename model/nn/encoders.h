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

// Frame tokens: Linear(207 -> D) + sinusoidal encoding of the frame index.
// With relative_time (ModelConfig::relative_time), also + rel_time(sinusoidal
// encoding of the frame's relative position in its clip, i / (n - 1) scaled to
// max_frames - 1, n = the clip's valid frames from the mask); rel_time is a
// Linear(D -> D) that starts at zero, so a model initialised from a checkpoint
// without it computes what that checkpoint computed.
class FrameEmbeddingImpl : public torch::nn::Module {
 public:
  FrameEmbeddingImpl(int64_t dim, bool relative_time, int64_t max_frames);
  // frames [B, N, 207], mask [B, N] bool (true = valid) -> [B, N, D].
  // `index` [B, N] float replaces the frame index 0..N-1 in its encoding
  // (undefined = the frame index). rowwise: the projection a sample at a
  // time (RowLinear, layers.h).
  torch::Tensor forward(const torch::Tensor& frames, const torch::Tensor& mask,
                        const torch::Tensor& index = {}, bool rowwise = false);

 private:
  int64_t dim_, max_frames_;
  torch::nn::Linear proj_{nullptr};
  torch::nn::Linear rel_time_{nullptr};  // only with relative_time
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
