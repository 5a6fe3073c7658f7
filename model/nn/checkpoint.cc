#include "model/nn/checkpoint.h"


#include <filesystem>
#include <fstream>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "model/io/atomic_dir.h"
#include "model/io/safetensors.h"
#include "model/text/learned_text_encoder.h"
#include "model/text/word_vectors.h"

namespace motionedit::nn {
namespace {

namespace fs = std::filesystem;

// Frozen text-encoder weights come from the encoder's own files.
bool IsExternal(const std::string& name, const torch::Tensor& t) {
  return name.rfind("text_encoder.", 0) == 0 && !t.requires_grad();
}

absl::Status WriteStats(const std::string& path, const data::FeatureStats& stats, const data::TargetStats* ts) {
  io::TensorMap t = data::FeatureStatsTensors(stats);
  auto vec = [](const auto& a) { return std::vector<double>(a.begin(), a.end()); };
  std::map<std::string, std::string> meta = {{"frames", std::to_string(stats.frames)}};
  if (ts) {
    t["sdtw_mean"] = io::TensorData::FromDoubles({motion::kNumRotationChannels}, vec(ts->mean));
    t["sdtw_std"] = io::TensorData::FromDoubles({motion::kNumRotationChannels}, vec(ts->std));
    meta["sdtw_mode"] = ts->mode;
  }
  return io::WriteSafeTensors(path, t, meta);
}

// The learned encoder's frozen word table travels with the checkpoint as
// vocab.safetensors (the file copied as is, or an in-memory table written),
// and the saved config points at it by a path relative to the folder.
absl::Status WriteVocabulary(const fs::path& dir, EditModel& model, ModelConfig* config) {
  auto* learned = dynamic_cast<text::LearnedTextEncoderImpl*>(&model->text_encoder());
  if (!learned) return absl::OkStatus();
  const text::WordVectorTable& table = learned->table();
  const fs::path out = dir / kVocabularyFile;
  std::error_code ec;
  if (fs::is_regular_file(table.source(), ec)) {
    fs::copy_file(table.source(), out, fs::copy_options::overwrite_existing, ec);
    if (ec) return absl::InternalError(absl::StrFormat("cannot copy %s to %s: %s", table.source(), out.string(),
                                                       ec.message()));
  } else {
    std::vector<std::string> words(table.size());
    std::vector<float> vectors(static_cast<size_t>(table.size()) * table.dim());
    for (int r = 0; r < table.size(); ++r) {
      words[r] = table.word(r);
      table.CopyRow(r, vectors.data() + static_cast<size_t>(r) * table.dim());
    }
    if (absl::Status s = text::WriteWordVectorTable(out.string(), words, vectors, table.dim(), "F32"); !s.ok())
      return s;
  }
  auto written = text::WordVectorTable::Load(out.string());
  if (!written.ok()) return written.status();
  config->text.path = kVocabularyFile;
  config->text.hash = (*written)->content_hash();
  return absl::OkStatus();
}

}  // namespace

std::map<std::string, torch::Tensor> CheckpointTensors(EditModel& model) {
  std::map<std::string, torch::Tensor> out;
  for (const auto& p : model->named_parameters())
    if (!IsExternal(p.key(), p.value())) out[p.key()] = p.value();
  for (const auto& b : model->named_buffers())
    if (b.key().rfind("text_encoder.", 0) != 0) out[b.key()] = b.value();
  return out;
}

absl::Status SaveCheckpoint(const std::string& dir, EditModel& model, const data::FeatureStats& stats,
                            const data::TargetStats* target_stats,
                            const std::map<std::string, std::string>& metadata) {
  auto staging = io::CreateStagingDirectory(dir);
  if (!staging.ok()) return staging.status();
  const fs::path tmp(*staging);
  io::TensorMap tensors;
  for (const auto& [name, t] : CheckpointTensors(model)) {
    auto cpu = t.detach().to(torch::kCPU, torch::kFloat).contiguous();
    std::vector<int64_t> shape(cpu.sizes().begin(), cpu.sizes().end());
    std::vector<float> values(cpu.data_ptr<float>(), cpu.data_ptr<float>() + cpu.numel());
    tensors[name] = io::TensorData::FromFloats(shape, values);
  }
  std::map<std::string, std::string> meta = metadata;
  meta["format"] = "motionedit-checkpoint";
  meta["model"] = model->config().name;
  if (absl::Status s = io::WriteSafeTensors((tmp / "model.safetensors").string(), tensors, meta); !s.ok()) return s;
  if (absl::Status s = WriteStats((tmp / "stats.safetensors").string(), stats, target_stats); !s.ok()) return s;
  ModelConfig saved = model->config();
  if (absl::Status s = WriteVocabulary(tmp, model, &saved); !s.ok()) return s;
  std::ofstream config(tmp / "config.json");
  config << ModelConfigToJson(saved) << "\n";
  config.close();
  if (!config) return absl::InternalError(absl::StrFormat("cannot write %s/config.json", tmp.string()));
  return io::CommitStagingDirectory(*staging, dir);
}

absl::StatusOr<Checkpoint> LoadCheckpoint(const std::string& dir, std::shared_ptr<text::TextEncoderImpl> text,
                                          const torch::Device& device) {
  auto config = LoadModelConfig((fs::path(dir) / "config.json").string());
  if (!config.ok()) return config.status();
  // A relative text.path (the bundled vocab.safetensors) is inside the folder.
  if (!config->text.path.empty() && fs::path(config->text.path).is_relative())
    config->text.path = (fs::path(dir) / config->text.path).string();
  absl::StatusOr<EditModel> model = text ? MakeEditModel(*config, text) : MakeEditModel(*config);
  if (!model.ok()) return model.status();
  auto file = io::SafeTensorsFile::Load((fs::path(dir) / "model.safetensors").string());
  if (!file.ok()) return file.status();
  auto expected = CheckpointTensors(*model);
  for (const auto& name : file->names())
    if (!expected.count(name))
      return absl::InvalidArgumentError(
          absl::StrFormat("%s/model.safetensors: unexpected tensor '%s' (not part of a '%s' model)", dir, name,
                          ArchitectureName(config->architecture)));
  {
    torch::NoGradGuard no_grad;
    for (auto& [name, param] : expected) {
      auto t = file->Get(name);
      if (!t.ok())
        return absl::InvalidArgumentError(absl::StrFormat("%s/model.safetensors: missing tensor '%s'", dir, name));
      const std::vector<int64_t> want(param.sizes().begin(), param.sizes().end());
      if ((*t)->shape != want)
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s/model.safetensors: tensor '%s' has shape [%s], the config needs [%s]", dir, name,
            absl::StrJoin((*t)->shape, ", "), absl::StrJoin(want, ", ")));
      auto values = (*t)->ToFloats();
      if (!values.ok()) return values.status();
      param.copy_(torch::from_blob(values->data(), param.sizes(), torch::kFloat).to(param.dtype()));
    }
  }
  Checkpoint ck;
  ck.config = *config;
  ck.model = *std::move(model);
  ck.model->to(device);
  ck.model->eval();
  ck.metadata = file->metadata();
  auto stats = data::ReadFeatureStats((fs::path(dir) / "stats.safetensors").string());
  if (!stats.ok()) return stats.status();
  ck.stats = *stats;
  auto sfile = io::SafeTensorsFile::Load((fs::path(dir) / "stats.safetensors").string());
  if (sfile.ok() && sfile->Contains("sdtw_mean")) {
    data::TargetStats ts;
    auto m = (*sfile->Get("sdtw_mean"))->ToDoubles();
    auto s = (*sfile->Get("sdtw_std"))->ToDoubles();
    if (!m.ok() || !s.ok() || m->size() != ts.mean.size() || s->size() != ts.std.size())
      return absl::InvalidArgumentError(absl::StrFormat("%s/stats.safetensors: bad sdtw statistics", dir));
    std::copy(m->begin(), m->end(), ts.mean.begin());
    std::copy(s->begin(), s->end(), ts.std.begin());
    auto it = sfile->metadata().find("sdtw_mode");
    ts.mode = it == sfile->metadata().end() ? config->sdtw_mode : it->second;
    ck.target_stats = ts;
  }
  return ck;
}

absl::StatusOr<Checkpoint> LoadCheckpoint(const std::string& dir, const torch::Device& device) {
  return LoadCheckpoint(dir, nullptr, device);
}

}  // namespace motionedit::nn
