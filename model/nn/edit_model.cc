#include "model/nn/edit_model.h"

#include <cmath>

#include "absl/strings/str_format.h"
#include "model/data/edits.h"
#include "model/motion/features.h"

namespace motionedit::nn {
namespace {

torch::Tensor Param(torch::nn::Module* m, const char* name, int64_t dim) {
  return m->register_parameter(name, torch::randn({dim}) * 0.02);
}

// Pads dim 1 of a tensor to `len` with zeros (false for bool masks).
torch::Tensor PadTo(const torch::Tensor& x, int64_t len) {
  if (!x.defined() || x.size(1) == len) return x;
  // constant_pad_nd pads the last dimensions first: pad only dim 1.
  const std::vector<int64_t> pad = x.dim() == 3 ? std::vector<int64_t>{0, 0, 0, len - x.size(1)}
                                                : std::vector<int64_t>{0, len - x.size(1)};
  if (x.scalar_type() == torch::kBool) return torch::constant_pad_nd(x.to(torch::kByte), pad, 0).to(torch::kBool);
  return torch::constant_pad_nd(x, pad, 0);
}

}  // namespace

Condition Condition::Select(const torch::Tensor& index) const {
  auto pick = [&](const torch::Tensor& x) { return x.defined() ? x.index_select(0, index) : x; };
  return {pick(tokens),       pick(mask),          pick(text),  pick(similarity_logits),
          pick(joint_change), pick(source_frames), pick(words), pick(words_mask),
          pick(aligned_source), pick(tempo)};
}

Condition Condition::Cat(const std::vector<Condition>& parts) {
  int64_t lc = 0, ns = 0, lw = 0, na = 0;
  for (const auto& p : parts) {
    lc = std::max(lc, p.tokens.size(1));
    if (p.similarity_logits.defined()) ns = std::max(ns, p.similarity_logits.size(1));
    if (p.words.defined()) lw = std::max(lw, p.words.size(1));
    if (p.aligned_source.defined()) na = std::max(na, p.aligned_source.size(1));
  }
  // One member over all parts (padded along dim 1 to `len` when > 0);
  // undefined unless every part has it.
  const auto cat = [&parts](torch::Tensor Condition::*member, int64_t len) -> torch::Tensor {
    std::vector<torch::Tensor> xs;
    for (const auto& p : parts) {
      if (!(p.*member).defined()) return {};
      xs.push_back(len > 0 ? PadTo(p.*member, len) : p.*member);
    }
    return xs.empty() ? torch::Tensor() : torch::cat(xs);
  };
  return {cat(&Condition::tokens, lc),        cat(&Condition::mask, lc),
          cat(&Condition::text, 0),           cat(&Condition::similarity_logits, ns),
          cat(&Condition::joint_change, 0),   cat(&Condition::source_frames, 0),
          cat(&Condition::words, lw),         cat(&Condition::words_mask, lw),
          cat(&Condition::aligned_source, na), cat(&Condition::tempo, 0)};
}

EditModelImpl::EditModelImpl(const ModelConfig& config, std::shared_ptr<text::TextEncoderImpl> text_encoder)
    : config_(config), text_encoder_(std::move(text_encoder)) {
  const int64_t d = config.d_model, ff = static_cast<int64_t>(config.ff_mult) * d;
  register_module("text_encoder", text_encoder_);
  null_text_ = Param(this, "null_text", text_encoder_->output_dim());
  null_source_ = Param(this, "null_source", d);
  sep_ = Param(this, "sep", d);
  cond_type_ = Param(this, "cond_type", d);
  target_type_ = Param(this, "target_type", d);
  text_proj_ = register_module("text_proj", torch::nn::Linear(text_encoder_->output_dim(), d));
  if (config.separator_text) sep_text_ = register_module("sep_text", torch::nn::Linear(d, d));
  // The architecture's modules, registered here in the checkpoints' order.
  condition_ = MakeConditionEncoder(config, [this](const std::string& name, std::shared_ptr<torch::nn::Module> m) {
    return register_module(name, std::move(m));
  });
  target_embed_ = register_module("target_embed", FrameEmbedding(d, config.relative_time, config.max_frames));
  t_embed_ = register_module("t_embed", TimestepEmbedding(d));
  blocks_ = register_module("blocks", torch::nn::ModuleList());
  for (int i = 0; i < config.dit_layers; ++i) blocks_->push_back(DiTBlock(d, config.heads, ff, config.dropout));
  final_norm_ = register_module("final_norm",
                                torch::nn::LayerNorm(torch::nn::LayerNormOptions({d}).elementwise_affine(false).eps(1e-6)));
  final_ada_ = register_module("final_ada", torch::nn::Linear(d, 2 * d));
  out_ = register_module("out", torch::nn::Linear(d, motion::kFeatureDims));
  // Last, so that a model with it lists every other tensor in the same order.
  if (config.lambda_text_joints > 0)
    text_joints_ = register_module("text_joints", torch::nn::Linear(text_encoder_->output_dim(), motion::kNumJoints));
  // After it, for the same reason.
  if (config.word_attention) {
    null_word_ = Param(this, "null_word", d);
    word_proj_ = register_module("word_proj", torch::nn::Linear(text_encoder_->output_dim(), d));
    word_attn_ = register_module("word_attn", torch::nn::ModuleList());
    for (int i = 0; i < config.dit_layers; ++i) word_attn_->push_back(WordAttention(d, config.heads));
  }
  // After it, for the same reason.
  if (config.lambda_text_family > 0)
    text_family_ = register_module(
        "text_family", torch::nn::Linear(text_encoder_->output_dim(), static_cast<int64_t>(data::AllEditFamilies().size())));
  // After it, for the same reason.
  if (config.source_input) source_in_ = register_module("source_in", torch::nn::Linear(motion::kFeatureDims, d));
  // After it, for the same reason.
  if (config.source_gate) source_gate_ = register_module("source_gate", torch::nn::Linear(d, motion::kFeatureDims));
  // After it, for the same reason.
  if (config.lambda_text_side > 0)
    text_side_ = register_module("text_side", torch::nn::Linear(text_encoder_->output_dim(), 2));
  // After it, for the same reason.
  if (config.tempo_input) {
    tempo_in_ = register_module("tempo_in", torch::nn::Linear(1, d));
    tempo_out_ = register_module("tempo_out", torch::nn::Linear(d, d));
  }
  // After it, for the same reason.
  if (config.lambda_length > 0) text_length_ = register_module("text_length", torch::nn::Linear(text_encoder_->output_dim(), 1));
  torch::NoGradGuard no_grad;
  for (auto* lin : {&final_ada_, &out_, &source_in_, &source_gate_, &tempo_out_}) {
    if (!*lin) continue;
    (*lin)->weight.zero_();
    (*lin)->bias.zero_();
  }
}

absl::StatusOr<torch::Tensor> EditModelImpl::EncodeText(const std::vector<std::string>& texts) {
  return text_encoder_->Encode(texts, null_text_.device());
}

absl::StatusOr<text::TextStates> EditModelImpl::EncodeTextStates(const std::vector<std::string>& texts) {
  return text_encoder_->EncodeStates(texts, null_text_.device());
}

torch::Tensor EditModelImpl::TextJointLogits(const torch::Tensor& text) {
  return text_joints_ ? text_joints_(text) : torch::Tensor();
}

torch::Tensor EditModelImpl::TextFamilyLogits(const torch::Tensor& text) {
  return text_family_ ? text_family_(text) : torch::Tensor();
}

torch::Tensor EditModelImpl::TextSideLogits(const torch::Tensor& text) {
  return text_side_ ? text_side_(text) : torch::Tensor();
}

torch::Tensor EditModelImpl::TextLengthLogRatio(const torch::Tensor& text) {
  return text_length_ ? text_length_(text).squeeze(-1) : torch::Tensor();
}

Condition EditModelImpl::EncodeCondition(const torch::Tensor& source, const torch::Tensor& source_mask,
                                         const torch::Tensor& text, const torch::Tensor& drop_text,
                                         const torch::Tensor& drop_source) {
  TORCH_CHECK(!config_.word_attention, "a word-attention model needs the instruction's word states (EncodeTextStates)");
  text::TextStates states;
  states.pooled = text;
  return EncodeCondition(source, source_mask, states, drop_text, drop_source);
}

Condition EditModelImpl::EncodeCondition(const torch::Tensor& source, const torch::Tensor& source_mask,
                                         const text::TextStates& states, const torch::Tensor& drop_text,
                                         const torch::Tensor& drop_source) {
  const torch::Tensor& text = states.pooled;
  const int64_t b = source.size(0);
  torch::Tensor text_vec = text;
  if (drop_text.defined()) text_vec = torch::where(drop_text.view({b, 1}), null_text_.unsqueeze(0), text);
  const torch::Tensor tp = text_proj_(text_vec);
  Condition c;
  EncodedSource encoded = condition_->Encode(source, source_mask, tp);
  c.tokens = std::move(encoded.tokens);
  c.similarity_logits = std::move(encoded.similarity_logits);
  c.joint_change = std::move(encoded.joint_change);
  torch::Tensor mask = std::move(encoded.mask);
  c.source_frames = source_mask.sum(1).to(torch::kFloat);
  if (drop_source.defined()) {
    c.source_frames = torch::where(drop_source, torch::zeros_like(c.source_frames), c.source_frames);
    // A dropped source leaves one valid token: the learned null source.
    auto null_tokens = torch::zeros_like(c.tokens);
    null_tokens.select(1, 0).copy_(null_source_.unsqueeze(0).expand({b, -1}));
    auto null_mask = torch::zeros_like(mask);
    null_mask.select(1, 0).fill_(true);
    c.tokens = torch::where(drop_source.view({b, 1, 1}), null_tokens, c.tokens);
    mask = torch::where(drop_source.view({b, 1}), null_mask, mask);
  }
  c.tokens = c.tokens + cond_type_;
  c.mask = mask;
  c.text = tp;
  if (config_.source_input) {
    torch::Tensor keep = source_mask.unsqueeze(-1).to(source.dtype());
    if (drop_source.defined()) keep = keep * (~drop_source).view({b, 1, 1}).to(source.dtype());
    c.aligned_source = source * keep;
  }
  if (config_.word_attention) {
    TORCH_CHECK(states.words.defined() && states.mask.defined() && states.words.size(0) == b,
                "word attention: the text states have no word states for ", b, " rows");
    // The null word, then the words, padded to one length for every
    // instruction (so that a batch's padding never depends on its members).
    const int64_t lw = std::max<int64_t>(config_.text.max_tokens, states.words.size(1));
    torch::Tensor words_mask = PadTo(states.mask, lw);
    if (drop_text.defined()) words_mask = words_mask & ~drop_text.view({b, 1});
    const auto first = torch::ones({b, 1}, words_mask.options());
    c.words = torch::cat({null_word_.view({1, 1, -1}).expand({b, 1, -1}), word_proj_(PadTo(states.words, lw))}, 1);
    c.words_mask = torch::cat({first, words_mask}, 1);
  }
  return c;
}

Condition EditModelImpl::NullCondition(int64_t batch, int64_t source_frames) {
  Condition c;
  c.tokens = (null_source_ + cond_type_).view({1, 1, -1}).expand({batch, 1, -1}).contiguous();
  c.mask = torch::ones({batch, 1}, torch::TensorOptions().dtype(torch::kBool).device(null_source_.device()));
  c.text = text_proj_(null_text_.unsqueeze(0)).expand({batch, -1}).contiguous();
  c.source_frames = torch::zeros({batch}, null_source_.options());
  if (config_.tempo_input) c.tempo = torch::zeros({batch}, null_source_.options());  // no source, no tempo
  if (config_.source_input) c.aligned_source = torch::zeros({batch, 1, motion::kFeatureDims}, null_source_.options());
  if (config_.word_attention) {  // the null word alone, padded as EncodeCondition pads
    const int64_t lw = config_.text.max_tokens + 1;
    c.words = torch::zeros({batch, lw, null_word_.size(0)}, null_word_.options());
    c.words.select(1, 0).copy_(null_word_.unsqueeze(0).expand({batch, -1}));
    c.words_mask = torch::zeros({batch, lw}, c.mask.options());
    c.words_mask.select(1, 0).fill_(true);
  }
  return c;
}

torch::Tensor EditModelImpl::Denoise(const torch::Tensor& x_t, const torch::Tensor& target_mask,
                                     const torch::Tensor& t, const Condition& cond, bool rowwise) {
  const int64_t b = x_t.size(0), lc = cond.tokens.size(1), nt = x_t.size(1);
  auto c = t_embed_(t, rowwise);
  if (tempo_in_) {  // tempo_input: log(source / target frames), 0 where the condition has none
    const torch::Tensor r = cond.tempo.defined() ? cond.tempo.to(c.device()).to(c.dtype()).view({b, 1})
                                                 : torch::zeros({b, 1}, c.options());
    c = c + RowLinear(tempo_out_, torch::silu(RowLinear(tempo_in_, r, rowwise)), rowwise);
  }
  torch::Tensor index;  // the target's frame-index encoding, counted in source frames
  if (config_.target_on_source_time && cond.source_frames.defined()) {
    const auto ns = cond.source_frames.to(x_t.device());
    const auto valid = target_mask.sum(1).to(torch::kFloat);
    const auto scale = torch::where((ns > 0) & (valid > 1), (ns - 1).clamp_min(0) / (valid - 1).clamp_min(1),
                                    torch::ones_like(ns));
    index = torch::arange(nt, x_t.options().dtype(torch::kFloat)).unsqueeze(0) * scale.unsqueeze(1);
  }
  auto target = target_embed_->forward(x_t, target_mask, index, rowwise) + target_type_;
  torch::Tensor aligned;  // source_input: the source frame each target frame stands on
  if (source_in_) {
    TORCH_CHECK(cond.aligned_source.defined(), "source_input: the condition has no aligned source");
    aligned = cond.aligned_source.to(x_t.device());
    aligned = aligned.size(1) >= nt ? aligned.narrow(1, 0, nt) : PadTo(aligned, nt);
    target = target + RowLinear(source_in_, aligned, rowwise);
  }
  auto sep = (config_.separator_text ? sep_ + RowLinear(sep_text_, cond.text, rowwise) : sep_.expand({b, sep_.size(0)}))
                 .unsqueeze(1);
  auto seq = torch::cat({cond.tokens, sep, target}, 1);
  auto mask = torch::cat({cond.mask, torch::ones({b, 1}, target_mask.options()), target_mask}, 1);
  const torch::Tensor bias = AttentionBias(mask, config_.heads, seq.size(1));
  torch::Tensor word_bias;
  if (word_attn_) {
    TORCH_CHECK(cond.words.defined(), "word attention: the condition has no word tokens");
    word_bias = AttentionBias(cond.words_mask, config_.heads, seq.size(1));
  }
  for (size_t i = 0; i < blocks_->size(); ++i) {
    seq = (*blocks_)[i]->as<DiTBlock>()->forward(seq, c, bias, rowwise);
    if (word_attn_) seq = (*word_attn_)[i]->as<WordAttention>()->forward(seq, cond.words, word_bias, rowwise);
  }
  auto out = seq.narrow(1, lc + 1, nt);
  auto mod = RowLinear(final_ada_, torch::silu(c), rowwise).unsqueeze(1).chunk(2, -1);
  const auto hidden = final_norm_(out) * (1 + mod[1]) + mod[0];
  auto x = RowLinear(out_, hidden, rowwise);
  if (source_gate_) {  // z ⊙ s (ModelConfig::source_gate), z at most source_gate_max
    auto z = RowLinear(source_gate_, hidden, rowwise);
    if (std::isfinite(config_.source_gate_max)) z = z.clamp_max(config_.source_gate_max);
    x = x + z * aligned;
  }
  return x;
}

absl::StatusOr<EditModel> MakeEditModel(const ModelConfig& config, std::shared_ptr<text::TextEncoderImpl> text) {
  if (absl::Status s = ValidateModelConfig(config); !s.ok()) return s;
  if (!text) return absl::InvalidArgumentError("MakeEditModel needs a text encoder");
  return EditModel(config, std::move(text));
}

absl::StatusOr<EditModel> MakeEditModel(const ModelConfig& config) {
  if (absl::Status s = ValidateModelConfig(config); !s.ok()) return s;
  auto text = text::MakeTextEncoder(config.text);
  if (!text.ok()) return text.status();
  return EditModel(config, *std::move(text));
}

}  // namespace motionedit::nn
