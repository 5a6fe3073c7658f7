// Transformer building blocks shared by the encoders and the DiT: multi-head
// attention with key-padding masks, pre-LN encoder layers, adaLN-Zero DiT
// blocks, sinusoidal encodings and the timestep embedding.
//
// Modules are owned by their parent module (registered submodules). Forward
// passes are not thread-safe on one instance (the engine thread owns them).
// Masks: bool [B, L], true = a real token (attended to).
#ifndef MOTIONEDIT_MODEL_NN_LAYERS_H_
#define MOTIONEDIT_MODEL_NN_LAYERS_H_

#include <torch/torch.h>

namespace motionedit::nn {

// Sinusoidal encoding of positions or timesteps: [..] -> [.., dim].
torch::Tensor Sinusoidal(const torch::Tensor& positions, int64_t dim);

// Additive attention bias for a key mask [B, Lk] (true = valid): float
// [B * heads, lq, Lk], 0 for valid keys and -1e9 for padding. Undefined when
// the mask is undefined (no bias). Computed once and shared by every layer of
// a stack (the mask does not change between layers).
torch::Tensor AttentionBias(const torch::Tensor& key_mask, int64_t heads, int64_t lq);

class AttentionImpl : public torch::nn::Module {
 public:
  AttentionImpl(int64_t dim, int64_t heads);
  // query [B, Lq, D], key_value [B, Lk, D], key_mask [B, Lk] (true = valid;
  // undefined = all valid). Every row must have at least one valid key.
  torch::Tensor forward(const torch::Tensor& query, const torch::Tensor& key_value,
                        const torch::Tensor& key_mask = {});
  // The same with a precomputed AttentionBias(key_mask, heads(), Lq);
  // rowwise: the projections one sample at a time (RowLinear).
  torch::Tensor Attend(const torch::Tensor& query, const torch::Tensor& key_value, const torch::Tensor& bias,
                       bool rowwise = false);
  int64_t heads() const { return heads_; }

 private:
  int64_t heads_;
  torch::nn::Linear q_{nullptr}, k_{nullptr}, v_{nullptr}, out_{nullptr};
};
TORCH_MODULE(Attention);

class FeedForwardImpl : public torch::nn::Module {
 public:
  FeedForwardImpl(int64_t dim, int64_t hidden, double dropout);
  torch::Tensor forward(const torch::Tensor& x, bool rowwise = false);

 private:
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
  torch::nn::Dropout drop_{nullptr};
};
TORCH_MODULE(FeedForward);

// Pre-LN transformer encoder layer (self-attention + feed-forward).
class EncoderLayerImpl : public torch::nn::Module {
 public:
  EncoderLayerImpl(int64_t dim, int64_t heads, int64_t ff, double dropout);
  // bias: AttentionBias(mask, heads, L) (undefined = no padding).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& bias);
  int64_t heads() const { return attn_->heads(); }

 private:
  torch::nn::LayerNorm ln1_{nullptr}, ln2_{nullptr};
  Attention attn_{nullptr};
  FeedForward ff_{nullptr};
  torch::nn::Dropout drop_{nullptr};
};
TORCH_MODULE(EncoderLayer);

// A stack of encoder layers with a final LayerNorm.
class EncoderStackImpl : public torch::nn::Module {
 public:
  EncoderStackImpl(int64_t layers, int64_t dim, int64_t heads, int64_t ff, double dropout);
  torch::Tensor forward(torch::Tensor x, const torch::Tensor& mask);

 private:
  int64_t heads_;
  torch::nn::ModuleList layers_;
  torch::nn::LayerNorm norm_{nullptr};
};
TORCH_MODULE(EncoderStack);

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

// linear(x) for x [B, ...]; rowwise: one sample (x[i]) at a time, so each
// sample's result is the same whatever B is. The BLAS library's kernels
// otherwise round differently with the matrix's row count (OpenBLAS: a
// linear of 80 rows differs by 6e-7 from the same rows inside 96); the CPU
// engine's chunked steps need results independent of the chunking
// (docs/engine.md "CPU chunks").
torch::Tensor RowLinear(torch::nn::Linear& linear, const torch::Tensor& x, bool rowwise);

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
