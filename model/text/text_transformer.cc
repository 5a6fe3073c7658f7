#include "model/text/text_transformer.h"

#include <filesystem>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "model/io/safetensors.h"
#include "model/text/content_hash.h"

namespace motionedit::text {
namespace {

constexpr char kPrefix[] = "text_model.";

std::string ShapeString(c10::IntArrayRef shape) {
  return absl::StrCat("[", absl::StrJoin(shape.vec(), ", "), "]");
}

}  // namespace

ClipEmbeddingsImpl::ClipEmbeddingsImpl(int64_t vocab_size, int64_t context_length, int64_t width) {
  token_embedding = register_module("token_embedding", torch::nn::Embedding(vocab_size, width));
  position_embedding =
      register_module("position_embedding", torch::nn::Embedding(context_length, width));
}

ClipTextModelImpl::ClipTextModelImpl(const ClipTextConfig& config) : config_(config) {
  embeddings = register_module(
      "embeddings", ClipEmbeddings(config.vocab_size, config.context_length, config.width));
  layers::LayerOptions layer;
  layer.dim = config.width;
  layer.heads = config.heads;
  layer.ff = config.intermediate;
  layer.activation = config.activation;
  layer.layer_norm_eps = config.layer_norm_eps;
  layer.names = layers::kClipNames;
  encoder = register_module("encoder", layers::EncoderStack(config.layers, layer, /*final_norm=*/false));
  final_layer_norm = register_module(
      "final_layer_norm",
      torch::nn::LayerNorm(torch::nn::LayerNormOptions({config.width}).eps(config.layer_norm_eps)));
}

torch::Tensor ClipTextModelImpl::Hidden(const torch::Tensor& ids) {
  TORCH_CHECK(ids.dim() == 2 && ids.size(1) <= config_.context_length,
              "CLIP ids must be [B, L] with L <= ", config_.context_length);
  const int64_t l = ids.size(1);
  const auto dev = ids.device();
  torch::Tensor x =
      embeddings->token_embedding(ids) +
      embeddings->position_embedding(torch::arange(l, torch::dtype(torch::kLong).device(dev)));
  const torch::Tensor causal =
      torch::full({l, l}, -std::numeric_limits<float>::infinity(), x.options()).triu(1);
  return final_layer_norm(encoder->ForwardWithBias(x, causal));
}

torch::Tensor ClipTextModelImpl::Pooled(const torch::Tensor& ids, const torch::Tensor& eot_index) {
  const torch::Tensor h = Hidden(ids);
  const torch::Tensor rows = torch::arange(h.size(0), eot_index.options());
  return h.index({rows, eot_index});
}

absl::StatusOr<std::shared_ptr<ClipTextModelImpl>> LoadClipTextModel(const std::string& directory) {
  const std::string path = (std::filesystem::path(directory) / "model.safetensors").string();
  absl::StatusOr<io::SafeTensorsFile> file = io::SafeTensorsFile::Load(path);
  if (!file.ok()) return file.status();
  const auto missing = [&](const std::string& name) {
    return absl::NotFoundError(
        absl::StrCat("CLIP weights ", path, ": missing tensor '", name, "'"));
  };
  const auto matrix =
      [&](const std::string& short_name) -> absl::StatusOr<const io::TensorData*> {
    const std::string name = kPrefix + short_name;
    if (!file->Contains(name)) return missing(name);
    const io::TensorData* t = *file->Get(name);
    if (t->shape.size() != 2 || t->shape[0] <= 0 || t->shape[1] <= 0)
      return absl::InvalidArgumentError(absl::StrCat("CLIP weights ", path, ": tensor '", name,
                                                     "' has shape ", ShapeString(t->shape),
                                                     ", expected a matrix"));
    return t;
  };

  ClipTextConfig config;
  absl::StatusOr<const io::TensorData*> tok = matrix("embeddings.token_embedding.weight");
  if (!tok.ok()) return tok.status();
  absl::StatusOr<const io::TensorData*> pos = matrix("embeddings.position_embedding.weight");
  if (!pos.ok()) return pos.status();
  absl::StatusOr<const io::TensorData*> fc1 = matrix("encoder.layers.0.mlp.fc1.weight");
  if (!fc1.ok()) return fc1.status();
  config.vocab_size = (*tok)->shape[0];
  config.width = (*tok)->shape[1];
  config.context_length = (*pos)->shape[0];
  config.intermediate = (*fc1)->shape[0];
  config.layers = 0;
  while (file->Contains(
      absl::StrCat(kPrefix, "encoder.layers.", config.layers, ".self_attn.q_proj.weight")))
    ++config.layers;
  if (config.layers == 0)
    return missing(absl::StrCat(kPrefix, "encoder.layers.0.self_attn.q_proj.weight"));
  config.heads = config.width % 64 == 0 ? config.width / 64 : 0;

  // Optional config.json (Hugging Face CLIPConfig with text_config, or a CLIPTextConfig).
  const std::string config_path = (std::filesystem::path(directory) / "config.json").string();
  if (std::filesystem::exists(config_path)) {
    nlohmann::json j;
    try {
      std::ifstream in(config_path);
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      return absl::InvalidArgumentError(absl::StrCat(config_path, ": invalid JSON: ", e.what()));
    }
    const nlohmann::json* text = &j;
    for (const char* key : {"text_config", "text_config_dict"})
      if (j.contains(key) && j[key].is_object()) {
        text = &j[key];
        break;
      }
    try {
      if (text->contains("num_attention_heads"))
        config.heads = text->at("num_attention_heads").get<int64_t>();
      if (text->contains("layer_norm_eps"))
        config.layer_norm_eps = text->at("layer_norm_eps").get<double>();
      if (text->contains("hidden_act")) {
        const std::string act = text->at("hidden_act").get<std::string>();
        if (act == "quick_gelu")
          config.activation = Activation::kQuickGelu;
        else if (act == "gelu")
          config.activation = Activation::kGelu;
        else
          return absl::InvalidArgumentError(absl::StrCat(config_path, ": hidden_act '", act,
                                                         "' is not supported (quick_gelu, gelu)"));
      }
      if (text->contains("hidden_size") && text->at("hidden_size").get<int64_t>() != config.width)
        return absl::InvalidArgumentError(absl::StrCat(config_path, ": hidden_size ",
                                                       text->at("hidden_size").dump(), " but ",
                                                       path, " has width ", config.width));
      if (text->contains("num_hidden_layers") &&
          text->at("num_hidden_layers").get<int64_t>() != config.layers)
        return absl::InvalidArgumentError(
            absl::StrCat(config_path, ": num_hidden_layers ", text->at("num_hidden_layers").dump(),
                         " but ", path, " has ", config.layers, " layers"));
    } catch (const nlohmann::json::exception& e) {
      return absl::InvalidArgumentError(absl::StrCat(config_path, ": ", e.what()));
    }
  }
  if (config.heads <= 0 || config.width % config.heads != 0)
    return absl::InvalidArgumentError(absl::StrCat(
        "CLIP weights ", path, ": cannot use ", config.heads, " attention heads for width ",
        config.width, " (set text_config.num_attention_heads in config.json)"));

  auto model = std::make_shared<ClipTextModelImpl>(config);
  torch::NoGradGuard no_grad;
  ContentHash hash;
  for (auto& item : model->named_parameters(/*recurse=*/true)) {
    const std::string name = kPrefix + item.key();
    torch::Tensor& param = item.value();
    if (!file->Contains(name)) return missing(name);
    const io::TensorData& t = **file->Get(name);
    if (!c10::IntArrayRef(t.shape).equals(param.sizes()))
      return absl::InvalidArgumentError(absl::StrCat("CLIP weights ", path, ": tensor '", name,
                                                     "' has shape ", ShapeString(t.shape),
                                                     ", expected ", ShapeString(param.sizes())));
    absl::StatusOr<std::vector<float>> values = t.ToFloats();
    if (!values.ok())
      return absl::InvalidArgumentError(absl::StrCat("CLIP weights ", path, ": tensor '", name,
                                                     "': ", values.status().message()));
    param.copy_(torch::from_blob(values->data(), param.sizes(), torch::kFloat));
    param.set_requires_grad(false);
    hash.UpdateField(name);
    hash.UpdateField(t.dtype);
    hash.UpdateField(ShapeString(t.shape));
    hash.Update(t.bytes.data(), t.bytes.size());
  }
  model->content_hash_ = hash.Hex();
  model->eval();
  return model;
}

}  // namespace motionedit::text
