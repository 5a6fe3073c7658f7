// The one transformer layer stack of the project, below both the text
// encoders (model/text/) and the edit model (model/nn/): multi-head attention
// with an additive bias, the feed-forward block, pre-LN encoder layers and
// stacks. Parameter names are a LayerNames value, so one implementation loads
// both our checkpoints (kMotionEditNames: "attn.q", "ln1", "ff.fc1") and
// Hugging Face's CLIP text model (kClipNames: "self_attn.q_proj",
// "layer_norm1", "mlp.fc1").
//
// Modules are owned by their parent module (registered submodules). Forward
// passes are not thread-safe on one instance (one thread at a time, as any
// torch::nn::Module). Masks: bool [B, L], true = a real token (attended to).
#ifndef MOTIONEDIT_MODEL_LAYERS_TRANSFORMER_H_
#define MOTIONEDIT_MODEL_LAYERS_TRANSFORMER_H_

#include <torch/torch.h>

namespace motionedit::layers {

enum class Activation { kGelu, kQuickGelu };  // quick_gelu = x * sigmoid(1.702 x)

// The submodule names of one layer, and the order they are registered in
// (which the order of named_parameters follows: an optimizer's saved state and
// the CLIP content hash depend on it).
struct LayerNames {
  const char* attn;
  const char* q;
  const char* k;
  const char* v;
  const char* out;
  const char* ln1;
  const char* ln2;
  const char* ff;
  const char* fc1;
  const char* fc2;
  const char* drop;
  bool attention_first;  // attn, ln1, ff, ln2 (CLIP) instead of ln1, ln2, attn, ff
};
inline constexpr LayerNames kMotionEditNames{"attn", "q",   "k",   "v",   "out",  "ln1",
                                             "ln2",  "ff",  "fc1", "fc2", "drop", false};
inline constexpr LayerNames kClipNames{"self_attn",   "q_proj", "k_proj", "v_proj", "out_proj", "layer_norm1",
                                       "layer_norm2", "mlp",    "fc1",    "fc2",    "dropout",  true};

struct LayerOptions {
  int64_t dim = 0;
  int64_t heads = 1;
  int64_t ff = 0;  // hidden width of the feed-forward block
  double dropout = 0;
  Activation activation = Activation::kGelu;
  double layer_norm_eps = 1e-5;
  LayerNames names = kMotionEditNames;
};

// Additive attention bias for a key mask [B, Lk] (true = valid): float
// [B * heads, lq, Lk], 0 for valid keys and -1e9 for padding. Undefined when
// the mask is undefined (no bias). Computed once and shared by every layer of
// a stack (the mask does not change between layers).
torch::Tensor AttentionBias(const torch::Tensor& key_mask, int64_t heads, int64_t lq);

// linear(x) for x [B, ...]; rowwise: one sample (x[i]) at a time, so each
// sample's result is the same whatever B is. The BLAS library's kernels
// otherwise round differently with the matrix's row count (OpenBLAS: a
// linear of 80 rows differs by 6e-7 from the same rows inside 96); the CPU
// engine's chunked steps need results independent of the chunking
// (docs/engine.md "CPU chunks").
torch::Tensor RowLinear(torch::nn::Linear& linear, const torch::Tensor& x, bool rowwise);

class AttentionImpl : public torch::nn::Module {
 public:
  AttentionImpl(int64_t dim, int64_t heads, const LayerNames& names = kMotionEditNames);
  // query [B, Lq, D], key_value [B, Lk, D], key_mask [B, Lk] (true = valid;
  // undefined = all valid). Every row must have at least one valid key.
  torch::Tensor forward(const torch::Tensor& query, const torch::Tensor& key_value,
                        const torch::Tensor& key_mask = {});
  // The same with an additive bias that broadcasts to [B * heads, Lq, Lk]
  // (AttentionBias, or a causal [Lq, Lk] with -inf above the diagonal;
  // undefined = none); rowwise: the projections one sample at a time.
  torch::Tensor Attend(const torch::Tensor& query, const torch::Tensor& key_value, const torch::Tensor& bias,
                       bool rowwise = false);
  int64_t heads() const { return heads_; }
  // Zeroes the output projection: the attention then adds nothing (a new
  // residual branch that starts as the identity).
  void ZeroOutput();

 private:
  int64_t heads_;
  torch::nn::Linear q_{nullptr}, k_{nullptr}, v_{nullptr}, out_{nullptr};
};
TORCH_MODULE(Attention);

class FeedForwardImpl : public torch::nn::Module {
 public:
  FeedForwardImpl(int64_t dim, int64_t hidden, double dropout, Activation activation = Activation::kGelu,
                  const LayerNames& names = kMotionEditNames);
  torch::Tensor forward(const torch::Tensor& x, bool rowwise = false);

 private:
  Activation activation_;
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
  torch::nn::Dropout drop_{nullptr};
};
TORCH_MODULE(FeedForward);

// Pre-LN transformer encoder layer: x + attn(ln1(x)), then + ff(ln2(.)).
class EncoderLayerImpl : public torch::nn::Module {
 public:
  explicit EncoderLayerImpl(const LayerOptions& options);
  EncoderLayerImpl(int64_t dim, int64_t heads, int64_t ff, double dropout)
      : EncoderLayerImpl(LayerOptions{dim, heads, ff, dropout}) {}
  // bias: as Attention::Attend (undefined = no padding).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& bias);
  int64_t heads() const { return attn_->heads(); }

 private:
  torch::nn::LayerNorm ln1_{nullptr}, ln2_{nullptr};
  Attention attn_{nullptr};
  FeedForward ff_{nullptr};
  torch::nn::Dropout drop_{nullptr};
};
TORCH_MODULE(EncoderLayer);

// `layers` encoder layers under "layers", then (final_norm) a LayerNorm "norm".
class EncoderStackImpl : public torch::nn::Module {
 public:
  EncoderStackImpl(int64_t layers, const LayerOptions& options, bool final_norm);
  EncoderStackImpl(int64_t layers, int64_t dim, int64_t heads, int64_t ff, double dropout)
      : EncoderStackImpl(layers, LayerOptions{dim, heads, ff, dropout}, /*final_norm=*/true) {}
  // x [B, L, D], mask [B, L] (true = valid; undefined = all valid).
  torch::Tensor forward(torch::Tensor x, const torch::Tensor& mask);
  // The same with an additive bias (as Attention::Attend), e.g. a causal one.
  torch::Tensor ForwardWithBias(torch::Tensor x, const torch::Tensor& bias);
  int64_t size() const { return static_cast<int64_t>(layers_->size()); }

 private:
  int64_t heads_;
  torch::nn::ModuleList layers_;
  torch::nn::LayerNorm norm_{nullptr};
};
TORCH_MODULE(EncoderStack);

}  // namespace motionedit::layers

#endif  // MOTIONEDIT_MODEL_LAYERS_TRANSFORMER_H_
