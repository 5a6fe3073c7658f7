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

torch::Tensor DiTBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& c, const torch::Tensor& bias,
                                    bool rowwise) {
  auto mod = RowLinear(ada_, torch::silu(c), rowwise).unsqueeze(1).chunk(6, -1);
  auto h = ln1_(x) * (1 + mod[1]) + mod[0];
  auto y = x + mod[2] * attn_->Attend(h, h, bias, rowwise);
  auto h2 = ln2_(y) * (1 + mod[4]) + mod[3];
  return y + mod[5] * ff_->forward(h2, rowwise);
}

WordAttentionImpl::WordAttentionImpl(int64_t dim, int64_t heads) {
  ln_ = register_module("ln", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dim}).elementwise_affine(false).eps(1e-6)));
  attn_ = register_module("attn", Attention(dim, heads));
  attn_->ZeroOutput();
}

torch::Tensor WordAttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& words, const torch::Tensor& bias,
                                         bool rowwise) {
  return x + attn_->Attend(ln_(x), words, bias, rowwise);
}

TimestepEmbeddingImpl::TimestepEmbeddingImpl(int64_t dim) : dim_(dim) {
  fc1_ = register_module("fc1", torch::nn::Linear(dim, dim));
  fc2_ = register_module("fc2", torch::nn::Linear(dim, dim));
}

torch::Tensor TimestepEmbeddingImpl::forward(const torch::Tensor& t, bool rowwise) {
  return RowLinear(fc2_, torch::silu(RowLinear(fc1_, Sinusoidal(t, dim_), rowwise)), rowwise);
}

}  // namespace motionedit::nn
