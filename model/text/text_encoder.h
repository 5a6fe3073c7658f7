// Text encoders behind one interface: `learned` (frozen pretrained word
// vectors under a small transformer trained jointly with the model; the bundled
// default) and `clip` (CLIP's text transformer loaded from a Hugging Face
// directory). Both return one pooled vector per instruction (the EOT token's
// output); the model projects it to its width D. EncodeStates adds every
// token's state (the edit model's word attention). See docs/text.md.
//
// Ownership: created by MakeTextEncoder and owned by the model (it is a
// registered submodule). Only trainable parts are registered parameters and so
// saved in the checkpoint: the `learned` encoder's small transformer (the
// word-vector table is plain memory, never a parameter or buffer); the `clip`
// encoder registers nothing (its frozen weights are held aside, with
// requires_grad = false, and moved to the Encode device on first use).
// Frozen inputs are referenced by config.path plus content_hash().
// Thread-safety: Encode may run on one thread at a time per instance (the
// engine thread); tokenisation is thread-safe.
#ifndef MOTIONEDIT_MODEL_TEXT_TEXT_ENCODER_H_
#define MOTIONEDIT_MODEL_TEXT_TEXT_ENCODER_H_

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "absl/status/statusor.h"

namespace motionedit::text {

struct TextEncoderConfig {
  std::string kind = "learned";  // "learned" or "clip"
  // learned: path of the word-vector table (safetensors, see docs/text.md);
  //          empty = DefaultWordVectorsPath() (model/text/word_vectors.h).
  // clip: Hugging Face directory with model.safetensors, vocab.json, merges.txt
  //       (and optionally config.json).
  std::string path;
  // When non-empty, MakeTextEncoder fails (FailedPrecondition) unless the
  // loaded table / CLIP text weights have this content_hash(); a checkpoint
  // stores the hash of the data it was trained with.
  std::string hash;
  // learned: at most max_tokens - 1 words, plus the EOT token. clip: ignored,
  // CLIP's own context length (77) applies.
  int max_tokens = 32;
  // learned only: the small transformer over the frozen vectors.
  int width = 128;
  int layers = 2;
  int heads = 4;
  double dropout = 0.1;  // on the residual branches, in train() mode only
};

// An instruction batch's per-token states beside the pooled vector.
struct TextStates {
  torch::Tensor pooled;  // [B, output_dim()], what Encode returns
  torch::Tensor words;   // [B, L, output_dim()]: every token's final state (learned: the words and
                         // the EOT token; clip: start, words and end), zeros after a row's last token
  torch::Tensor mask;    // [B, L] bool, true = a real token
};

class TextEncoderImpl : public torch::nn::Module {
 public:
  ~TextEncoderImpl() override = default;
  // The pooled vectors and the token states of one forward (the edit model's
  // word attention reads the states). Fails as Encode does.
  virtual absl::StatusOr<TextStates> EncodeStates(const std::vector<std::string>& texts,
                                                  const torch::Device& device) = 0;
  // [B, output_dim()] float pooled embeddings on `device`. Fails on an empty
  // batch or an instruction that is empty after normalisation.
  virtual absl::StatusOr<torch::Tensor> Encode(const std::vector<std::string>& texts,
                                               const torch::Device& device) = 0;
  virtual int output_dim() const = 0;
  virtual std::string kind() const = 0;
  // Content hash ("fnv1a64:...") of the frozen data loaded from config.path.
  virtual std::string content_hash() const = 0;
};

// Builds an encoder; loads its frozen weights (word vectors or CLIP) from
// config.path. Errors name the file and tensor.
absl::StatusOr<std::shared_ptr<TextEncoderImpl>> MakeTextEncoder(const TextEncoderConfig& config);

}  // namespace motionedit::text

#endif  // MOTIONEDIT_MODEL_TEXT_TEXT_ENCODER_H_
