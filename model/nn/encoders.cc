#include "model/nn/encoders.h"

#include <cmath>

#include "model/motion/features.h"

namespace motionedit::nn {
namespace {

constexpr int64_t kFeat = motion::kFeatureDims;

int64_t Ff(const ModelConfig& c) { return static_cast<int64_t>(c.ff_mult) * c.d_model; }

// Prepends the text token (and a true mask entry) to a token sequence.
std::pair<torch::Tensor, torch::Tensor> WithText(const torch::Tensor& tokens, const torch::Tensor& mask,
                                                 const torch::Tensor& text, const torch::Tensor& type) {
  auto t = (text + type).unsqueeze(1);
  auto m = torch::ones({mask.size(0), 1}, mask.options());
  return {torch::cat({t, tokens}, 1), torch::cat({m, mask}, 1)};
}

}  // namespace

FrameEmbeddingImpl::FrameEmbeddingImpl(int64_t dim, bool relative_time, int64_t max_frames)
    : dim_(dim), max_frames_(max_frames) {
  proj_ = register_module("proj", torch::nn::Linear(kFeat, dim));
  if (relative_time) {
    rel_time_ = register_module("rel_time", torch::nn::Linear(dim, dim));
    torch::NoGradGuard no_grad;
    rel_time_->weight.zero_();
    rel_time_->bias.zero_();
  }
}

torch::Tensor FrameEmbeddingImpl::forward(const torch::Tensor& frames, const torch::Tensor& mask,
                                          const torch::Tensor& index, bool rowwise) {
  auto frame = torch::arange(frames.size(1), frames.options().dtype(torch::kFloat));
  auto out = RowLinear(proj_, frames, rowwise) + (index.defined() ? Sinusoidal(index, dim_) : Sinusoidal(frame, dim_).unsqueeze(0));
  if (!rel_time_) return out;
  // Frame i of a clip of n valid frames sits at i / (n - 1) of it; padded
  // frames (i >= n) get positions past the end, which the masks ignore.
  auto span = (mask.sum(1, /*keepdim=*/true).to(torch::kFloat) - 1).clamp_min(1);
  auto relative = frame.unsqueeze(0) / span * static_cast<double>(max_frames_ - 1);
  return out + rel_time_(Sinusoidal(relative, dim_));
}

TimeAnchoredImpl::TimeAnchoredImpl(const ModelConfig& c, int layers) {
  embed_ = register_module("embed", FrameEmbedding(c.d_model, c.relative_time, c.max_frames));
  text_type_ = register_parameter("text_type", torch::randn({c.d_model}) * 0.02);
  stack_ = register_module("stack", EncoderStack(layers, c.d_model, c.heads, Ff(c), c.dropout));
}

torch::Tensor TimeAnchoredImpl::forward(const torch::Tensor& source, const torch::Tensor& mask,
                                        const torch::Tensor& text) {
  auto [tokens, m] = WithText(embed_(source, mask), mask, text, text_type_);
  return stack_(tokens, m).narrow(1, 1, source.size(1));
}

JointAnchoredImpl::JointAnchoredImpl(const ModelConfig& c) : max_frames_(c.max_frames) {
  proj_ = register_module("proj", torch::nn::Linear(c.max_frames, c.d_model));
  channel_id_ = register_parameter("channel_id", torch::randn({kFeat, c.d_model}) * 0.02);
  text_type_ = register_parameter("text_type", torch::randn({c.d_model}) * 0.02);
  stack_ = register_module("stack", EncoderStack(c.joint_layers, c.d_model, c.heads, Ff(c), c.dropout));
}

torch::Tensor JointAnchoredImpl::forward(const torch::Tensor& source, const torch::Tensor& mask,
                                         const torch::Tensor& text) {
  const int64_t b = source.size(0), n = source.size(1);
  TORCH_CHECK(n <= max_frames_, "source has ", n, " frames; the joint-anchored projection takes at most ", max_frames_);
  // [B, N, K] -> [B, K, max_frames], padding zeroed.
  auto series = (source * mask.unsqueeze(-1).to(source.dtype())).transpose(1, 2);
  series = torch::constant_pad_nd(series, {0, max_frames_ - n});
  auto lengths = mask.sum(1).clamp_min(1).to(source.dtype()).view({b, 1, 1});
  auto tokens = proj_(series) * torch::sqrt(static_cast<double>(max_frames_) / lengths) + channel_id_.unsqueeze(0);
  auto all = torch::ones({b, kFeat}, mask.options());
  auto [seq, m] = WithText(tokens, all, text, text_type_);
  return stack_(seq, m).narrow(1, 1, kFeat);
}

CrossAxisFusionImpl::CrossAxisFusionImpl(const ModelConfig& c) {
  self_ = register_module("self", torch::nn::ModuleList());
  cross_ = register_module("cross", torch::nn::ModuleList());
  // The paper's block is a single cross-attention; the ablation alternates.
  const int extra = c.fusion_layers > 1 ? c.fusion_layers : 0;
  for (int i = 0; i < extra; ++i) self_->push_back(EncoderLayer(c.d_model, c.heads, Ff(c), c.dropout));
  for (int i = 0; i < std::max(1, c.fusion_layers); ++i)
    cross_->push_back(CrossAttentionBlock(c.d_model, c.heads, Ff(c), c.dropout));
}

torch::Tensor CrossAxisFusionImpl::forward(torch::Tensor h_time, const torch::Tensor& time_mask,
                                           const torch::Tensor& h_joint) {
  const torch::Tensor bias = self_->size() > 0 ? AttentionBias(time_mask, self_[0]->as<EncoderLayer>()->heads(),
                                                                h_time.size(1))
                                                : torch::Tensor();
  for (size_t i = 0; i < cross_->size(); ++i) {
    if (i < self_->size()) h_time = self_[i]->as<EncoderLayer>()->forward(h_time, bias);
    h_time = cross_[i]->as<CrossAttentionBlock>()->forward(h_time, h_joint, torch::Tensor());
  }
  return h_time;
}

}  // namespace motionedit::nn
