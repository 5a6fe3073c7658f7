// MakeTextEncoder and the `clip` encoder (CLIP tokenizer + frozen text tower).
#include "model/text/text_encoder.h"

#include <algorithm>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "model/text/clip_tokenizer.h"
#include "model/text/learned_text_encoder.h"
#include "model/text/text_transformer.h"
#include "model/text/word_vectors.h"

namespace motionedit::text {
namespace {

// The frozen CLIP text model is deliberately not a registered submodule: it
// is neither trained nor saved with the checkpoint (which references
// config.path + content_hash()), and it follows the Encode device lazily.
class ClipTextEncoderImpl : public TextEncoderImpl {
 public:
  ClipTextEncoderImpl(ClipTokenizer tokenizer, std::shared_ptr<ClipTextModelImpl> model)
      : tokenizer_(std::move(tokenizer)), model_(std::move(model)) {}

  absl::StatusOr<torch::Tensor> Encode(const std::vector<std::string>& texts,
                                       const torch::Device& device) override {
    absl::StatusOr<TextStates> states = EncodeStates(texts, device);
    if (!states.ok()) return states.status();
    return states->pooled;
  }

  absl::StatusOr<TextStates> EncodeStates(const std::vector<std::string>& texts,
                                          const torch::Device& device) override {
    if (texts.empty()) return absl::InvalidArgumentError("cannot encode an empty batch of texts");
    std::vector<ClipTokens> tokens;
    int64_t length = 0;
    for (const std::string& text : texts) {
      absl::StatusOr<ClipTokens> t = tokenizer_.Encode(text);
      if (!t.ok()) return t.status();
      if (t->eot_index <= 1)
        return absl::InvalidArgumentError(
            absl::StrCat("instruction '", text, "' has no tokens after normalisation"));
      length = std::max<int64_t>(length, t->eot_index + 1);
      tokens.push_back(*std::move(t));
    }
    // Causal attention: positions after the EOT never influence it, so the
    // batch is cut to its longest sequence instead of padded to 77.
    const int64_t b = static_cast<int64_t>(texts.size());
    torch::Tensor ids = torch::zeros({b, length}, torch::kLong);
    torch::Tensor eot = torch::zeros({b}, torch::kLong);
    for (int64_t i = 0; i < b; ++i) {
      std::copy(tokens[i].ids.begin(), tokens[i].ids.begin() + length,
                ids.data_ptr<int64_t>() + i * length);
      eot.data_ptr<int64_t>()[i] = tokens[i].eot_index;
    }
    try {
      torch::NoGradGuard no_grad;
      const torch::Device have = model_->final_layer_norm->weight.device();
      if (have.type() != device.type() || (device.has_index() && have.index() != device.index()))
        model_->to(device);
      const torch::Tensor eot_d = eot.to(device);
      const torch::Tensor h = model_->Hidden(ids.to(device));
      TextStates out;
      out.pooled = h.index({torch::arange(b, eot_d.options()), eot_d});
      out.mask = torch::arange(length, eot_d.options()).unsqueeze(0) <= eot_d.unsqueeze(1);
      out.words = h * out.mask.unsqueeze(-1).to(h.dtype());
      return out;
    } catch (const c10::Error& e) {
      return absl::InternalError(absl::StrCat("clip text encoder: ", e.what_without_backtrace()));
    }
  }

  int output_dim() const override { return static_cast<int>(model_->config().width); }
  std::string kind() const override { return "clip"; }
  std::string content_hash() const override { return model_->content_hash(); }

 private:
  ClipTokenizer tokenizer_;
  std::shared_ptr<ClipTextModelImpl> model_;
};

absl::StatusOr<std::shared_ptr<TextEncoderImpl>> MakeClip(const TextEncoderConfig& config) {
  if (config.path.empty())
    return absl::InvalidArgumentError(
        "clip text encoder: config.path must name a Hugging Face CLIP directory");
  absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> model = LoadClipTextModel(config.path);
  if (!model.ok()) return model.status();
  const std::filesystem::path dir(config.path);
  absl::StatusOr<ClipTokenizer> tokenizer =
      ClipTokenizer::Load((dir / "vocab.json").string(), (dir / "merges.txt").string(),
                          static_cast<int>((*model)->config().context_length));
  if (!tokenizer.ok()) return tokenizer.status();
  if (tokenizer->vocab_size() > (*model)->config().vocab_size)
    return absl::InvalidArgumentError(
        absl::StrCat((dir / "vocab.json").string(), " has ids up to ", tokenizer->vocab_size() - 1,
                     " but the token embedding of ", (dir / "model.safetensors").string(), " has ",
                     (*model)->config().vocab_size, " rows"));
  if (!config.hash.empty() && config.hash != (*model)->content_hash())
    return absl::FailedPreconditionError(
        absl::StrCat("CLIP weights in ", config.path, " have content hash ",
                     (*model)->content_hash(), ", the configuration expects ", config.hash));
  return std::make_shared<ClipTextEncoderImpl>(*std::move(tokenizer), *std::move(model));
}

}  // namespace

absl::StatusOr<std::shared_ptr<TextEncoderImpl>> MakeTextEncoder(const TextEncoderConfig& config) {
  if (config.kind == "clip") return MakeClip(config);
  if (config.kind != "learned")
    return absl::InvalidArgumentError(absl::StrCat("unknown text encoder kind '", config.kind,
                                                   "' (expected 'learned' or 'clip')"));
  const std::string path = config.path.empty() ? DefaultWordVectorsPath() : config.path;
  absl::StatusOr<std::shared_ptr<const WordVectorTable>> table = WordVectorTable::Load(path);
  if (!table.ok()) {
    if (absl::IsNotFound(table.status()) && !std::filesystem::exists(path))
      return absl::NotFoundError(
          absl::StrCat(table.status().message(), " (run scripts/fetch_word_vectors to create it)"));
    return table.status();
  }
  absl::StatusOr<std::shared_ptr<LearnedTextEncoderImpl>> encoder =
      MakeLearnedTextEncoder(config, *std::move(table));
  if (!encoder.ok()) return encoder.status();
  return std::shared_ptr<TextEncoderImpl>(*std::move(encoder));
}

}  // namespace motionedit::text
