// The text-based motion editing model: a condition encoder f(S, c) (fusion,
// simmotionedit or tmed, per config), the DiT denoiser g(M_t; f(S, c), t) and
// the auxiliary heads (frame-wise similarity; joint-wise Soft-DTW regression).
//
// The condition is computed once per request (EncodeCondition) and reused by
// every denoising step (Denoise), which takes a timestep per sample so that
// requests at different steps share one forward. Condition dropout for
// classifier-free guidance uses learned null embeddings: a dropped text is the
// null text vector; a dropped source is a single learned null-source token.
// With word_attention every DiT block also reads the instruction's word
// states (docs/model.md, "Word attention"); a dropped text leaves only the
// learned null word.
//
// Ownership: EditModel (a torch ModuleHolder) shares its Impl; the engine
// thread owns the instance it runs. Not thread-safe: one forward at a time.
#ifndef MOTIONEDIT_MODEL_NN_EDIT_MODEL_H_
#define MOTIONEDIT_MODEL_NN_EDIT_MODEL_H_

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "absl/status/statusor.h"
#include "model/nn/condition_encoder.h"
#include "model/nn/encoders.h"
#include "model/nn/layers.h"
#include "model/nn/model_config.h"
#include "model/text/text_encoder.h"

namespace motionedit::nn {

// The encoded condition of a batch of requests.
struct Condition {
  torch::Tensor tokens;             // [B, Lc, D] condition tokens for the DiT
  torch::Tensor mask;               // [B, Lc] bool, true = valid
  torch::Tensor text;               // [B, D] projected text (or null text)
  torch::Tensor similarity_logits;  // [B, Ns, 3] or undefined (no head)
  torch::Tensor joint_change;       // [B, 126] standardised Soft-DTW predictions, or undefined
  torch::Tensor source_frames;      // [B] float: the source's valid frames, 0 = no source (dropped, null)
  // word_attention only (undefined otherwise): the learned null word, then
  // the instruction's projected word states (none valid when the text is
  // dropped), padded to the config's text.max_tokens + 1.
  torch::Tensor words;              // [B, Lw, D]
  torch::Tensor words_mask;         // [B, Lw] bool, true = valid
  // source_input only (undefined otherwise): the source on the target's time
  // axis, zeros on padded frames and where the source is dropped (the null
  // condition: one frame of zeros); Denoise pads or cuts it to the target.
  torch::Tensor aligned_source;     // [B, Ns, 207]
  // tempo_input only (undefined = 0 for every row): log(source frames before
  // retiming / target frames) [B] float, set by the caller (EncodeCondition
  // sees only the retimed source); 0 in the null condition.
  torch::Tensor tempo;

  // Rows `index` of every tensor (used to slice and to batch conditions).
  Condition Select(const torch::Tensor& index) const;
  // Concatenates conditions along the batch, padding tokens to the longest.
  static Condition Cat(const std::vector<Condition>& parts);
};

class EditModelImpl : public torch::nn::Module {
 public:
  EditModelImpl(const ModelConfig& config, std::shared_ptr<text::TextEncoderImpl> text_encoder);

  const ModelConfig& config() const { return config_; }
  text::TextEncoderImpl& text_encoder() { return *text_encoder_; }

  // Pooled text vectors [B, text_dim] of the instructions.
  absl::StatusOr<torch::Tensor> EncodeText(const std::vector<std::string>& texts);
  // The pooled vectors and the word states (text_encoder.h) in one forward:
  // what EncodeCondition needs when config().word_attention is set.
  absl::StatusOr<text::TextStates> EncodeTextStates(const std::vector<std::string>& texts);
  // With lambda_text_joints > 0: logits [B, 22] of the joints an instruction
  // changes, from its pooled text vector [B, text_dim] alone (a training
  // signal; the sampler never uses it). Undefined without the head.
  torch::Tensor TextJointLogits(const torch::Tensor& text);
  // With lambda_text_family > 0: logits [B, F] of the instruction's edit
  // family (F = data::AllEditFamilies().size(), in that order), from the
  // pooled text vector alone (a training signal). Undefined without the head.
  torch::Tensor TextFamilyLogits(const torch::Tensor& text);
  // With lambda_text_side > 0: logits [B, 2] (left, right) of the body side
  // the edit changes alone (data::ChangedSide), from the pooled text vector
  // alone (a training signal). Undefined without the head.
  torch::Tensor TextSideLogits(const torch::Tensor& text);
  // With lambda_length > 0: log(target frames / source frames) [B] the
  // instruction asks for, from the pooled text vector alone (the engine's
  // length policy, engine/length_policy.h). Undefined without the head.
  torch::Tensor TextLengthLogRatio(const torch::Tensor& text);

  // source [B, Ns, 207] normalised features, source_mask [B, Ns];
  // text [B, text_dim] from EncodeText; drop_text / drop_source [B] bool
  // (true = replace by the null condition; undefined = keep all).
  // With config().word_attention this form fails (TORCH_CHECK): it has no
  // word states; use the TextStates form.
  Condition EncodeCondition(const torch::Tensor& source, const torch::Tensor& source_mask,
                            const torch::Tensor& text, const torch::Tensor& drop_text = {},
                            const torch::Tensor& drop_source = {});
  // text from EncodeTextStates (its rows may be expanded to the batch); the
  // words are read only with config().word_attention.
  Condition EncodeCondition(const torch::Tensor& source, const torch::Tensor& source_mask,
                            const text::TextStates& text, const torch::Tensor& drop_text = {},
                            const torch::Tensor& drop_source = {});

  // The fully unconditional condition (no text, no source) for `batch` rows
  // and a given source length; independent of any request (cacheable).
  Condition NullCondition(int64_t batch, int64_t source_frames);

  // x_t [B, Nt, 207], target_mask [B, Nt], t [B] int64 (the diffusion timestep
  // of each sample), cond with B rows -> prediction [B, Nt, 207] (epsilon or
  // x0 per config.prediction). rowwise: every linear runs a sample at a
  // time (RowLinear, layers.h), so that a sample's result does not depend on
  // the batch it is in — bit for bit (the CPU engine's chunks, docs/engine.md).
  torch::Tensor Denoise(const torch::Tensor& x_t, const torch::Tensor& target_mask, const torch::Tensor& t,
                        const Condition& cond, bool rowwise = false);

 private:
  ModelConfig config_;
  std::shared_ptr<text::TextEncoderImpl> text_encoder_;
  torch::Tensor null_text_, null_source_, sep_, cond_type_, target_type_, null_word_;
  torch::nn::Linear text_proj_{nullptr}, sep_text_{nullptr}, text_joints_{nullptr}, word_proj_{nullptr},
      text_family_{nullptr}, source_in_{nullptr}, source_gate_{nullptr},
      text_side_{nullptr}, tempo_in_{nullptr}, tempo_out_{nullptr},
      text_length_{nullptr};  // source_in_, source_gate_, tempo_out_: source_input, source_gate, tempo_input; start at zero
  torch::nn::ModuleList word_attn_{nullptr};  // one WordAttention per DiT block (word_attention)
  std::unique_ptr<ConditionEncoder> condition_;  // per architecture (condition_encoder.h)
  FrameEmbedding target_embed_{nullptr};
  TimestepEmbedding t_embed_{nullptr};
  torch::nn::ModuleList blocks_;
  torch::nn::LayerNorm final_norm_{nullptr};
  torch::nn::Linear final_ada_{nullptr}, out_{nullptr};
};
TORCH_MODULE(EditModel);

// Builds the model (and its text encoder) from a config.
absl::StatusOr<EditModel> MakeEditModel(const ModelConfig& config);
// As above with a given text encoder (tests, tools).
absl::StatusOr<EditModel> MakeEditModel(const ModelConfig& config, std::shared_ptr<text::TextEncoderImpl> text);

}  // namespace motionedit::nn

#endif  // MOTIONEDIT_MODEL_NN_EDIT_MODEL_H_
