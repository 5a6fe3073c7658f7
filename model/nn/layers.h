// The edit model's own blocks: cross-attention fusion, adaLN-Zero DiT blocks,
// sinusoidal encodings and the timestep embedding. Attention, feed-forward
// and encoder layers are the shared ones (model/layers/transformer.h).
//
// Modules are owned by their parent module (registered submodules). Forward
// passes are not thread-safe on one instance (the engine thread owns them).
// Masks: bool [B, L], true = a real token (attended to).
#ifndef MOTIONEDIT_MODEL_NN_LAYERS_H_
#define MOTIONEDIT_MODEL_NN_LAYERS_H_

#include <torch/torch.h>

#include "model/layers/transformer.h"

namespace motionedit::nn {

// Sinusoidal encoding of positions or timesteps: [..] -> [.., dim].
torch::Tensor Sinusoidal(const torch::Tensor& positions, int64_t dim);

// The transformer layers shared with the text encoders (model/layers/).
using layers::Attention;
using layers::AttentionBias;
using layers::EncoderLayer;
using layers::EncoderStack;
using layers::FeedForward;
using layers::RowLinear;

// Pre-LN cross-attention block: x + Attn(LN(x), kv) [+ FF], then optional norm.
class CrossAttentionBlockImpl : public torch::nn::Module {
 public:
  CrossAttentionBlockImpl(int64_t dim, int64_t heads, int64_t ff, double dropout);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& kv, const torch::Tensor& kv_mask);

 private:
  torch::nn::LayerNorm ln_q_{nullptr}, ln_kv_{nullptr}, ln_out_{nullptr};
  Attention attn_{nullptr};
  torch::nn::Dropout drop_{nullptr};
};
TORCH_MODULE(CrossAttentionBlock);

// DiT block with adaLN-Zero: the timestep embedding c [B, D] regresses shift,
// scale and gate of both sub-layers; the regression is zero-initialised so each
// block starts as the identity.
class DiTBlockImpl : public torch::nn::Module {
 public:
  DiTBlockImpl(int64_t dim, int64_t heads, int64_t ff, double dropout);
  // bias: AttentionBias(mask, heads, L) over the whole sequence.
  // rowwise: the per-sample adaLN linear runs one sample at a time, so its
  // result does not depend on the batch size (RowLinear).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& c, const torch::Tensor& bias,
                        bool rowwise = false);

 private:
  torch::nn::LayerNorm ln1_{nullptr}, ln2_{nullptr};
  Attention attn_{nullptr};
  FeedForward ff_{nullptr};
  torch::nn::Linear ada_{nullptr};
};
TORCH_MODULE(DiTBlock);

// Word attention (docs/model.md): x + Attn(LN(x), words), the instruction's
// word tokens as keys and values. The attention's output projection starts at
// zero, so a new block is the identity.
class WordAttentionImpl : public torch::nn::Module {
 public:
  WordAttentionImpl(int64_t dim, int64_t heads);
  // words [B, Lw, D]; bias: AttentionBias(words mask, heads, x.size(1)).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& words, const torch::Tensor& bias,
                        bool rowwise = false);

 private:
  torch::nn::LayerNorm ln_{nullptr};
  Attention attn_{nullptr};
};
TORCH_MODULE(WordAttention);

// Timestep -> [B, D]: sinusoidal then a 2-layer MLP with SiLU.
class TimestepEmbeddingImpl : public torch::nn::Module {
 public:
  explicit TimestepEmbeddingImpl(int64_t dim);
  torch::Tensor forward(const torch::Tensor& t, bool rowwise = false);

 private:
  int64_t dim_;
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
};
TORCH_MODULE(TimestepEmbedding);

}  // namespace motionedit::nn

#endif  // MOTIONEDIT_MODEL_NN_LAYERS_H_
