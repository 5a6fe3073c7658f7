#include "model/text/learned_text_encoder.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace motionedit::text {
namespace {

bool SameDevice(const torch::Device& want, const torch::Device& have) {
  return want.type() == have.type() &&
         (!want.has_index() || !have.has_index() || want.index() == have.index());
}

}  // namespace

LearnedTextEncoderImpl::LearnedTextEncoderImpl(const TextEncoderConfig& config,
                                               std::shared_ptr<const WordVectorTable> table)
    : config_(config), table_(std::move(table)), width_(config.width) {
  const int64_t dim = table_->dim();
  unk_ = register_parameter("unk", torch::zeros({dim}));
  in_proj_ = register_module("in_proj", torch::nn::Linear(dim, width_));
  position_ = register_parameter("position", torch::randn({config.max_tokens, width_}) * 0.02);
  eot_ = register_parameter("eot", torch::randn({width_}) * 0.02);
  // The model's own pre-LN encoder stack (GELU, final LayerNorm).
  encoder_ = register_module("encoder",
                             layers::EncoderStack(config.layers, width_, config.heads, 4 * width_, config.dropout));
}

absl::StatusOr<WordBatch> LearnedTextEncoderImpl::Gather(
    const std::vector<std::string>& texts) const {
  if (texts.empty()) return absl::InvalidArgumentError("cannot encode an empty batch of texts");
  std::vector<std::vector<WordToken>> tokens;
  tokens.reserve(texts.size());
  int64_t longest = 0;
  for (const std::string& text : texts) {
    absl::StatusOr<std::vector<WordToken>> t = table_->Tokenize(text, config_.max_tokens - 1);
    if (!t.ok()) return t.status();
    longest = std::max<int64_t>(longest, static_cast<int64_t>(t->size()));
    tokens.push_back(*std::move(t));
  }
  const int64_t b = static_cast<int64_t>(texts.size()), dim = table_->dim();
  WordBatch batch;
  batch.vectors = torch::zeros({b, longest, dim});
  batch.unknown = torch::zeros({b, longest}, torch::kBool);
  batch.lengths = torch::zeros({b}, torch::kLong);
  float* vectors = batch.vectors.data_ptr<float>();
  bool* unknown = batch.unknown.data_ptr<bool>();
  int64_t* lengths = batch.lengths.data_ptr<int64_t>();
  for (int64_t i = 0; i < b; ++i) {
    lengths[i] = static_cast<int64_t>(tokens[i].size());
    for (int64_t j = 0; j < lengths[i]; ++j) {
      const int row = tokens[i][j].row;
      table_->CopyRow(row, vectors + (i * longest + j) * dim);
      unknown[i * longest + j] = row == kUnknownWord;
    }
  }
  return batch;
}

torch::Tensor LearnedTextEncoderImpl::Forward(const WordBatch& batch) { return ForwardStates(batch).pooled; }

TextStates LearnedTextEncoderImpl::ForwardStates(const WordBatch& batch) {
  const torch::Device dev = in_proj_->weight.device();
  const torch::Tensor vectors = batch.vectors.to(dev);
  const torch::Tensor unknown = batch.unknown.to(dev);
  const torch::Tensor lengths = batch.lengths.to(dev);
  const int64_t b = vectors.size(0), l = vectors.size(1) + 1;  // + the EOT token

  torch::Tensor x = in_proj_(torch::where(unknown.unsqueeze(-1), unk_, vectors));
  x = torch::cat({x, torch::zeros({b, 1, width_}, x.options())}, 1);
  const torch::Tensor pos = torch::arange(l, lengths.options()).unsqueeze(0);  // [1, L]
  const torch::Tensor is_eot = pos == lengths.unsqueeze(1);                    // [B, L]
  x = torch::where(is_eot.unsqueeze(-1), eot_, x) + position_.slice(0, 0, l);
  const torch::Tensor valid = pos <= lengths.unsqueeze(1);  // words and the EOT token
  const torch::Tensor h = encoder_(x, valid);
  TextStates out;
  out.pooled = h.index({torch::arange(b, lengths.options()), lengths});
  out.words = h * valid.unsqueeze(-1).to(h.dtype());
  out.mask = valid;
  return out;
}

absl::StatusOr<torch::Tensor> LearnedTextEncoderImpl::Encode(const std::vector<std::string>& texts,
                                                             const torch::Device& device) {
  absl::StatusOr<TextStates> states = EncodeStates(texts, device);
  if (!states.ok()) return states.status();
  return states->pooled;
}

absl::StatusOr<TextStates> LearnedTextEncoderImpl::EncodeStates(const std::vector<std::string>& texts,
                                                                const torch::Device& device) {
  const torch::Device have = in_proj_->weight.device();
  if (!SameDevice(device, have))
    return absl::FailedPreconditionError(absl::StrCat("learned text encoder: parameters are on ",
                                                      have.str(), ", Encode asked for ",
                                                      device.str(), " (move the model first)"));
  absl::StatusOr<WordBatch> batch = Gather(texts);
  if (!batch.ok()) return batch.status();
  try {
    return ForwardStates(*batch);
  } catch (const c10::Error& e) {
    return absl::InternalError(absl::StrCat("learned text encoder: ", e.what_without_backtrace()));
  }
}

absl::StatusOr<std::shared_ptr<LearnedTextEncoderImpl>> MakeLearnedTextEncoder(
    const TextEncoderConfig& config, std::shared_ptr<const WordVectorTable> table) {
  if (!table) return absl::InvalidArgumentError("learned text encoder: no word-vector table");
  if (config.width <= 0 || config.heads <= 0 || config.width % config.heads != 0)
    return absl::InvalidArgumentError(absl::StrCat("learned text encoder: width ", config.width,
                                                   " must be a positive multiple of heads ",
                                                   config.heads));
  if (config.layers < 1)
    return absl::InvalidArgumentError(
        absl::StrCat("learned text encoder: layers must be >= 1, got ", config.layers));
  if (config.max_tokens < 2)
    return absl::InvalidArgumentError(
        absl::StrCat("learned text encoder: max_tokens must be >= 2, got ", config.max_tokens));
  if (config.dropout < 0.0 || config.dropout >= 1.0)
    return absl::InvalidArgumentError(
        absl::StrCat("learned text encoder: dropout must be in [0, 1), got ", config.dropout));
  if (!config.hash.empty() && config.hash != table->content_hash())
    return absl::FailedPreconditionError(absl::StrCat("word-vector table ", table->source(),
                                                      " has content hash ", table->content_hash(),
                                                      ", the configuration expects ", config.hash));
  return std::make_shared<LearnedTextEncoderImpl>(config, std::move(table));
}

}  // namespace motionedit::text
