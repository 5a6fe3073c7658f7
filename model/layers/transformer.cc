#include "model/layers/transformer.h"

#include <cmath>
#include <vector>

namespace motionedit::layers {

torch::Tensor AttentionBias(const torch::Tensor& key_mask, int64_t heads, int64_t lq) {
  if (!key_mask.defined()) return {};
  const int64_t b = key_mask.size(0), lk = key_mask.size(1);
  auto bias = torch::zeros({b, 1, 1, lk}, key_mask.options().dtype(torch::kFloat))
                  .masked_fill(key_mask.logical_not().view({b, 1, 1, lk}), -1e9);
  return bias.expand({b, heads, lq, lk}).reshape({b * heads, lq, lk});
}

torch::Tensor RowLinear(torch::nn::Linear& linear, const torch::Tensor& x, bool rowwise) {
  if (!rowwise || x.size(0) == 1) return linear(x);
  std::vector<torch::Tensor> rows;
  for (int64_t i = 0; i < x.size(0); ++i) rows.push_back(linear(x.narrow(0, i, 1)));
  return torch::cat(rows, 0);
}

AttentionImpl::AttentionImpl(int64_t dim, int64_t heads, const LayerNames& names) : heads_(heads) {
  TORCH_CHECK(heads > 0 && dim % heads == 0, "width ", dim, " is not a multiple of heads ", heads);
  q_ = register_module(names.q, torch::nn::Linear(dim, dim));
  k_ = register_module(names.k, torch::nn::Linear(dim, dim));
  v_ = register_module(names.v, torch::nn::Linear(dim, dim));
  out_ = register_module(names.out, torch::nn::Linear(dim, dim));
}

torch::Tensor AttentionImpl::forward(const torch::Tensor& query, const torch::Tensor& key_value,
                                     const torch::Tensor& key_mask) {
  return Attend(query, key_value, AttentionBias(key_mask, heads_, query.size(1)));
}

torch::Tensor AttentionImpl::Attend(const torch::Tensor& query, const torch::Tensor& key_value,
                                    const torch::Tensor& bias, bool rowwise) {
  const int64_t b = query.size(0), lq = query.size(1), lk = key_value.size(1), d = query.size(2);
  const int64_t hd = d / heads_;
  // [B, L, D] -> [B * heads, L, hd]: batched matrix products over (batch, head).
  auto split = [&](const torch::Tensor& x, int64_t l) {
    return x.view({b, l, heads_, hd}).transpose(1, 2).reshape({b * heads_, l, hd});
  };
  auto q = split(RowLinear(q_, query, rowwise), lq), k = split(RowLinear(k_, key_value, rowwise), lk),
       v = split(RowLinear(v_, key_value, rowwise), lk);
  const double scale = 1.0 / std::sqrt(static_cast<double>(hd));
  // One fused product: bias + scale * q k^T (no separate scaling or masking pass).
  auto scores = bias.defined() ? torch::baddbmm(bias, q, k.transpose(1, 2), 1.0, scale)
                               : torch::bmm(q * scale, k.transpose(1, 2));
  auto out = torch::bmm(torch::softmax(scores, -1), v);
  return RowLinear(out_, out.view({b, heads_, lq, hd}).transpose(1, 2).reshape({b, lq, d}), rowwise);
}

void AttentionImpl::ZeroOutput() {
  torch::NoGradGuard no_grad;
  out_->weight.zero_();
  out_->bias.zero_();
}

FeedForwardImpl::FeedForwardImpl(int64_t dim, int64_t hidden, double dropout, Activation activation,
                                 const LayerNames& names)
    : activation_(activation) {
  fc1_ = register_module(names.fc1, torch::nn::Linear(dim, hidden));
  fc2_ = register_module(names.fc2, torch::nn::Linear(hidden, dim));
  drop_ = register_module(names.drop, torch::nn::Dropout(dropout));
}

torch::Tensor FeedForwardImpl::forward(const torch::Tensor& x, bool rowwise) {
  torch::Tensor h = RowLinear(fc1_, x, rowwise);
  h = activation_ == Activation::kQuickGelu ? h * torch::sigmoid(1.702 * h) : torch::gelu(h);
  return RowLinear(fc2_, drop_(h), rowwise);
}

EncoderLayerImpl::EncoderLayerImpl(const LayerOptions& o) {
  const LayerNames& n = o.names;
  auto norm = [&] { return torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.dim}).eps(o.layer_norm_eps)); };
  auto attention = [&] { attn_ = register_module(n.attn, Attention(o.dim, o.heads, n)); };
  auto feed_forward = [&] { ff_ = register_module(n.ff, FeedForward(o.dim, o.ff, o.dropout, o.activation, n)); };
  if (n.attention_first) {
    attention();
    ln1_ = register_module(n.ln1, norm());
    feed_forward();
    ln2_ = register_module(n.ln2, norm());
  } else {
    ln1_ = register_module(n.ln1, norm());
    ln2_ = register_module(n.ln2, norm());
    attention();
    feed_forward();
  }
  drop_ = register_module(n.drop, torch::nn::Dropout(o.dropout));
}

torch::Tensor EncoderLayerImpl::forward(const torch::Tensor& x, const torch::Tensor& bias) {
  auto h = ln1_(x);
  auto y = x + drop_(attn_->Attend(h, h, bias));
  return y + drop_(ff_(ln2_(y)));
}

EncoderStackImpl::EncoderStackImpl(int64_t layers, const LayerOptions& options, bool final_norm)
    : heads_(options.heads) {
  layers_ = register_module("layers", torch::nn::ModuleList());
  for (int64_t i = 0; i < layers; ++i) layers_->push_back(EncoderLayer(options));
  if (final_norm)
    norm_ = register_module(
        "norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({options.dim}).eps(options.layer_norm_eps)));
}

torch::Tensor EncoderStackImpl::forward(torch::Tensor x, const torch::Tensor& mask) {
  const torch::Tensor bias = AttentionBias(mask, heads_, x.size(1));
  return ForwardWithBias(std::move(x), bias);
}

torch::Tensor EncoderStackImpl::ForwardWithBias(torch::Tensor x, const torch::Tensor& bias) {
  for (const auto& layer : *layers_) x = layer->as<EncoderLayer>()->forward(x, bias);
  return norm_ ? norm_(x) : x;
}

}  // namespace motionedit::layers
