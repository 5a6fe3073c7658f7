// Hugging Face's CLIP text model on the shared transformer layers
// (model/layers/transformer.h with kClipNames), named as Hugging Face names
// it so that its safetensors load by parameter name:
//   embeddings.{token_embedding,position_embedding}.weight
//   encoder.layers.{i}.self_attn.{q,k,v,out}_proj.{weight,bias}
//   encoder.layers.{i}.layer_norm{1,2}.{weight,bias}, .mlp.fc{1,2}.{weight,bias}
//   final_layer_norm.{weight,bias}
// (the file prefixes them with "text_model."). Layers are pre-LN: x + attn(ln1(x)),
// then x + mlp(ln2(x)).
//
// Ownership: modules are held by the encoder that builds them. Thread-safety:
// as any torch::nn::Module, one thread at a time per instance.
#ifndef MOTIONEDIT_MODEL_TEXT_TEXT_TRANSFORMER_H_
#define MOTIONEDIT_MODEL_TEXT_TEXT_TRANSFORMER_H_

#include <string>

#include <torch/torch.h>

#include "absl/status/statusor.h"
#include "model/layers/transformer.h"

namespace motionedit::text {

using layers::Activation;

// Sizes of a CLIP text transformer (inferred from the weights' shapes).
struct ClipTextConfig {
  int64_t vocab_size = 49408;
  int64_t context_length = 77;
  int64_t width = 512;
  int64_t layers = 12;
  int64_t heads = 8;
  int64_t intermediate = 2048;
  double layer_norm_eps = 1e-5;
  Activation activation = Activation::kQuickGelu;
};

class ClipEmbeddingsImpl : public torch::nn::Module {
 public:
  ClipEmbeddingsImpl(int64_t vocab_size, int64_t context_length, int64_t width);
  torch::nn::Embedding token_embedding{nullptr}, position_embedding{nullptr};
};
TORCH_MODULE(ClipEmbeddings);

// Hugging Face's CLIPTextModel: token + position embeddings, causal pre-LN
// layers, final layer norm; pooled output = the hidden state at the EOT token.
class ClipTextModelImpl : public torch::nn::Module {
 public:
  explicit ClipTextModelImpl(const ClipTextConfig& config);

  // ids [B, L] int64 with L <= context_length -> last hidden states [B, L, width]
  // (after final_layer_norm). Causal: position t depends on ids[:, :t+1] only.
  torch::Tensor Hidden(const torch::Tensor& ids);
  // [B, width]: Hidden(ids) at eot_index [B] (int64, the <|endoftext|> positions).
  torch::Tensor Pooled(const torch::Tensor& ids, const torch::Tensor& eot_index);

  const ClipTextConfig& config() const { return config_; }
  // ContentHash of the loaded text tensors (empty for a freshly built model).
  const std::string& content_hash() const { return content_hash_; }

  ClipEmbeddings embeddings{nullptr};
  layers::EncoderStack encoder{nullptr};  // layers::kClipNames, no final norm
  torch::nn::LayerNorm final_layer_norm{nullptr};

 private:
  friend absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> LoadClipTextModel(
      const std::string& directory);
  ClipTextConfig config_;
  std::string content_hash_;
};
TORCH_MODULE(ClipTextModel);

// Loads the text tower from a Hugging Face CLIP directory: model.safetensors
// (tensors "text_model.*"; vision tensors, text_projection and position_ids
// are ignored; F32/F16/BF16) and, when present, config.json (text_config:
// num_attention_heads, hidden_act, layer_norm_eps; otherwise heads =
// width / 64, quick_gelu, 1e-5). Sizes come from the shapes. The weights are
// frozen (requires_grad = false), on the CPU. Errors name the file and tensor.
absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> LoadClipTextModel(const std::string& directory);

}  // namespace motionedit::text

#endif  // MOTIONEDIT_MODEL_TEXT_TEXT_TRANSFORMER_H_
