#include "model/nn/layers.h"

#include <cmath>

namespace motionedit::nn {

torch::Tensor Sinusoidal(const torch::Tensor& positions, int64_t dim) {
  const int64_t half = dim / 2;
  auto freqs = torch::exp(-std::log(10000.0) *
                          torch::arange(half, positions.options().dtype(torch::kFloat)) / half);
  auto args = positions.to(torch::kFloat).unsqueeze(-1) * freqs;
  auto emb = torch::cat({torch::sin(args), torch::cos(args)}, -1);
  if (dim % 2) emb = torch::cat({emb, torch::zeros_like(emb.narrow(-1, 0, 1))}, -1);
  return emb;
}

torch::Tensor AttentionBias(const torch::Tensor& key_mask, int64_t heads, int64_t lq) {
  if (!key_mask.defined()) return {};
  const int64_t b = key_mask.size(0), lk = key_mask.size(1);
  auto bias = torch::zeros({b, 1, 1, lk}, key_mask.options().dtype(torch::kFloat))
                  .masked_fill(key_mask.logical_not().view({b, 1, 1, lk}), -1e9);
  return bias.expand({b, heads, lq, lk}).reshape({b * heads, lq, lk});
}

AttentionImpl::AttentionImpl(int64_t dim, int64_t heads) : heads_(heads) {
  q_ = register_module("q", torch::nn::Linear(dim, dim));
  k_ = register_module("k", torch::nn::Linear(dim, dim));
  v_ = register_module("v", torch::nn::Linear(dim, dim));
  out_ = register_module("out", torch::nn::Linear(dim, dim));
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

FeedForwardImpl::FeedForwardImpl(int64_t dim, int64_t hidden, double dropout) {
  fc1_ = register_module("fc1", torch::nn::Linear(dim, hidden));
  fc2_ = register_module("fc2", torch::nn::Linear(hidden, dim));
  drop_ = register_module("drop", torch::nn::Dropout(dropout));
}

torch::Tensor FeedForwardImpl::forward(const torch::Tensor& x, bool rowwise) {
  return RowLinear(fc2_, drop_(torch::gelu(RowLinear(fc1_, x, rowwise))), rowwise);
}

EncoderLayerImpl::EncoderLayerImpl(int64_t dim, int64_t heads, int64_t ff, double dropout) {
  ln1_ = register_module("ln1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
  ln2_ = register_module("ln2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
  attn_ = register_module("attn", Attention(dim, heads));
  ff_ = register_module("ff", FeedForward(dim, ff, dropout));
  drop_ = register_module("drop", torch::nn::Dropout(dropout));
}

torch::Tensor EncoderLayerImpl::forward(const torch::Tensor& x, const torch::Tensor& bias) {
  auto h = ln1_(x);
  auto y = x + drop_(attn_->Attend(h, h, bias));
  return y + drop_(ff_(ln2_(y)));
}

EncoderStackImpl::EncoderStackImpl(int64_t layers, int64_t dim, int64_t heads, int64_t ff, double dropout)
    : heads_(heads) {
  layers_ = register_module("layers", torch::nn::ModuleList());
  for (int64_t i = 0; i < layers; ++i) layers_->push_back(EncoderLayer(dim, heads, ff, dropout));
  norm_ = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
}

torch::Tensor EncoderStackImpl::forward(torch::Tensor x, const torch::Tensor& mask) {
  const torch::Tensor bias = AttentionBias(mask, heads_, x.size(1));
  for (const auto& layer : *layers_) x = layer->as<EncoderLayer>()->forward(x, bias);
  return norm_(x);
}

CrossAttentionBlockImpl::CrossAttentionBlockImpl(int64_t dim, int64_t heads, int64_t ff, double dropout) {
  ln_q_ = register_module("ln_q", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
  ln_kv_ = register_module("ln_kv", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
  ln_out_ = register_module("ln_out", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim})));
  attn_ = register_module("attn", Attention(dim, heads));
  drop_ = register_module("drop", torch::nn::Dropout(dropout));
}

torch::Tensor CrossAttentionBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& kv,
                                               const torch::Tensor& kv_mask) {
  // One multi-head cross-attention with residual and norm (the paper's fusion block).
  return ln_out_(x + drop_(attn_(ln_q_(x), ln_kv_(kv), kv_mask)));
}

DiTBlockImpl::DiTBlockImpl(int64_t dim, int64_t heads, int64_t ff, double dropout) {
  auto no_affine = torch::nn::LayerNormOptions({dim}).elementwise_affine(false).eps(1e-6);
  ln1_ = register_module("ln1", torch::nn::LayerNorm(no_affine));
  ln2_ = register_module("ln2", torch::nn::LayerNorm(no_affine));
  attn_ = register_module("attn", Attention(dim, heads));
  ff_ = register_module("ff", FeedForward(dim, ff, dropout));
  ada_ = register_module("ada", torch::nn::Linear(dim, 6 * dim));
  torch::NoGradGuard no_grad;
  ada_->weight.zero_();
  ada_->bias.zero_();
}

torch::Tensor RowLinear(torch::nn::Linear& linear, const torch::Tensor& x, bool rowwise) {
  if (!rowwise || x.size(0) == 1) return linear(x);
  std::vector<torch::Tensor> rows;
  for (int64_t i = 0; i < x.size(0); ++i) rows.push_back(linear(x.narrow(0, i, 1)));
  return torch::cat(rows, 0);
}

torch::Tensor DiTBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& c, const torch::Tensor& bias,
                                    bool rowwise) {
  auto mod = RowLinear(ada_, torch::silu(c), rowwise).unsqueeze(1).chunk(6, -1);
  auto h = ln1_(x) * (1 + mod[1]) + mod[0];
  auto y = x + mod[2] * attn_->Attend(h, h, bias, rowwise);
  auto h2 = ln2_(y) * (1 + mod[4]) + mod[3];
  return y + mod[5] * ff_->forward(h2, rowwise);
}

TimestepEmbeddingImpl::TimestepEmbeddingImpl(int64_t dim) : dim_(dim) {
  fc1_ = register_module("fc1", torch::nn::Linear(dim, dim));
  fc2_ = register_module("fc2", torch::nn::Linear(dim, dim));
}

torch::Tensor TimestepEmbeddingImpl::forward(const torch::Tensor& t, bool rowwise) {
  return RowLinear(fc2_, torch::silu(RowLinear(fc1_, Sinusoidal(t, dim_), rowwise)), rowwise);
}

}  // namespace motionedit::nn
