// The `learned` text encoder: each instruction's words (WordVectorTable
// rules) -> their frozen 100-d vectors, gathered on the CPU per batch (unknown
// words -> a learned UNK vector) -> Linear(dim -> width) + learned position
// embedding, a learned EOT token appended after the last word -> `layers`
// pre-LN transformer layers (GELU, key-padding mask) -> final LayerNorm;
// pooled output = the EOT token's state, [B, width].
//
// Parameters (all trainable, all saved in checkpoints): unk [dim],
// in_proj, position [max_tokens, width], eot [width], encoder.layers.*,
// final_norm. The table is shared, read-only memory, not a parameter/buffer.
//
// Ownership: built by MakeTextEncoder / MakeLearnedTextEncoder, owned by the
// model; holds a shared_ptr to the table. Thread-safety: one thread at a time
// per instance (Tokenize/Gather alone are thread-safe).
#ifndef MOTIONEDIT_MODEL_TEXT_LEARNED_TEXT_ENCODER_H_
#define MOTIONEDIT_MODEL_TEXT_LEARNED_TEXT_ENCODER_H_

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "absl/status/statusor.h"
#include "model/text/text_encoder.h"
#include "model/layers/transformer.h"
#include "model/text/word_vectors.h"

namespace motionedit::text {

// A batch of tokenised instructions on the CPU.
struct WordBatch {
  torch::Tensor vectors;  // [B, L, dim] float, zeros for unknown words and padding
  torch::Tensor unknown;  // [B, L] bool, true where the word is not in the table
  torch::Tensor lengths;  // [B] int64, words per instruction (>= 1)
};

class LearnedTextEncoderImpl : public TextEncoderImpl {
 public:
  // config must be valid (MakeLearnedTextEncoder checks it).
  LearnedTextEncoderImpl(const TextEncoderConfig& config,
                         std::shared_ptr<const WordVectorTable> table);

  absl::StatusOr<torch::Tensor> Encode(const std::vector<std::string>& texts,
                                       const torch::Device& device) override;
  absl::StatusOr<TextStates> EncodeStates(const std::vector<std::string>& texts,
                                          const torch::Device& device) override;
  int output_dim() const override { return width_; }
  std::string kind() const override { return "learned"; }
  std::string content_hash() const override { return table_->content_hash(); }

  // Tokenises and gathers the rows of a batch (CPU only; no parameters used).
  absl::StatusOr<WordBatch> Gather(const std::vector<std::string>& texts) const;
  // The pooled output of a gathered batch, on the parameters' device.
  torch::Tensor Forward(const WordBatch& batch);
  // Its pooled output and every token's state (the words, then EOT).
  TextStates ForwardStates(const WordBatch& batch);

  const WordVectorTable& table() const { return *table_; }
  const TextEncoderConfig& config() const { return config_; }

 private:
  TextEncoderConfig config_;
  std::shared_ptr<const WordVectorTable> table_;
  int width_;
  torch::Tensor unk_, position_, eot_;
  torch::nn::Linear in_proj_{nullptr};
  layers::EncoderStack encoder_{nullptr};
};
TORCH_MODULE(LearnedTextEncoder);

// Checks config (width % heads == 0, layers >= 1, max_tokens >= 2,
// config.hash against the table) and builds the encoder over `table` (the
// loaded file or a small in-memory table from WordVectorTable::FromVectors).
absl::StatusOr<std::shared_ptr<LearnedTextEncoderImpl>> MakeLearnedTextEncoder(
    const TextEncoderConfig& config, std::shared_ptr<const WordVectorTable> table);

}  // namespace motionedit::text

#endif  // MOTIONEDIT_MODEL_TEXT_LEARNED_TEXT_ENCODER_H_
