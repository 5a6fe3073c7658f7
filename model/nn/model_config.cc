#include "model/nn/model_config.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "nlohmann/json.hpp"

namespace motionedit::nn {
namespace {

using nlohmann::json;

bool OneOf(const std::string& v, std::initializer_list<const char*> options) {
  for (const char* o : options)
    if (v == o) return true;
  return false;
}

}  // namespace

absl::StatusOr<Architecture> ParseArchitecture(absl::string_view name) {
  if (name == "fusion") return Architecture::kFusion;
  if (name == "simmotionedit") return Architecture::kSimMotionEdit;
  if (name == "tmed") return Architecture::kTmed;
  return absl::InvalidArgumentError(absl::StrFormat("architecture '%s' is not fusion, simmotionedit or tmed", name));
}

const char* ArchitectureName(Architecture architecture) {
  switch (architecture) {
    case Architecture::kFusion:
      return "fusion";
    case Architecture::kSimMotionEdit:
      return "simmotionedit";
    case Architecture::kTmed:
      return "tmed";
  }
  return "?";
}

std::vector<std::string> PresetNames() {
  return {"paper", "small", "tiny", "tmed-small", "simmotionedit-small", "tmed-paper", "simmotionedit-paper"};
}

absl::StatusOr<ModelConfig> PresetConfig(const std::string& name) {
  ModelConfig c;
  if (name == "paper" || name == "tmed-paper" || name == "simmotionedit-paper") {
    c.d_model = 512;
    c.heads = 8;
    c.time_layers = 4;
    c.joint_layers = 4;
    c.cond_layers = 4;
    c.dit_layers = 8;
    c.text.kind = "clip";
    c.text.max_tokens = 77;
    c.separator_text = false;  // the paper's Table 4 setting
  } else if (name == "small" || name == "tmed-small" || name == "simmotionedit-small") {
    // Sized for a 2-core CPU (docs/performance.md): head dim 64 as in the
    // paper's 512/8, a 2x feed-forward; DDPM-300 on 4 s in under 10 s.
    c.d_model = 128;
    c.heads = 2;
    c.ff_mult = 2;
    c.time_layers = 2;
    c.joint_layers = 2;
    c.cond_layers = 2;
    c.dit_layers = 4;
    c.text.width = 128;
  } else if (name == "tiny") {
    c.d_model = 32;
    c.heads = 2;
    c.time_layers = 1;
    c.joint_layers = 1;
    c.cond_layers = 1;
    c.dit_layers = 2;
    c.max_frames = 120;
    c.dropout = 0.0;
    c.text.width = 32;
    c.text.layers = 1;
    c.text.heads = 2;
    c.text.dropout = 0.0;
  } else {
    return absl::NotFoundError(absl::StrFormat("unknown model preset '%s' (known: %s)", name,
                                               absl::StrJoin(PresetNames(), ", ")));
  }
  c.name = name == "paper" ? "fusion-paper" : name == "small" ? "fusion-small" : name;
  if (name.rfind("tmed", 0) == 0) c.architecture = Architecture::kTmed;
  if (name.rfind("simmotionedit", 0) == 0) c.architecture = Architecture::kSimMotionEdit;
  if (c.architecture != Architecture::kFusion) c.joint_head = false;
  if (c.architecture == Architecture::kTmed) c.similarity_head = false;
  return c;
}

absl::Status ValidateModelConfig(const ModelConfig& c) {
  auto bad = [](const std::string& m) { return absl::InvalidArgumentError("model config: " + m); };
  if (c.d_model <= 0 || c.heads <= 0 || c.d_model % c.heads != 0)
    return bad(absl::StrFormat("d_model %d must be a positive multiple of heads %d", c.d_model, c.heads));
  if (c.ff_mult <= 0) return bad("ff_mult must be > 0");
  if (!(c.lambda_text_joints >= 0)) return bad(absl::StrFormat("lambda_text_joints must be >= 0, got %g", c.lambda_text_joints));
  if (!(c.lambda_text_family >= 0)) return bad(absl::StrFormat("lambda_text_family must be >= 0, got %g", c.lambda_text_family));
  if (!(c.lambda_text_side >= 0)) return bad(absl::StrFormat("lambda_text_side must be >= 0, got %g", c.lambda_text_side));
  if (!(c.lambda_length >= 0)) return bad(absl::StrFormat("lambda_length must be >= 0, got %g", c.lambda_length));
  if (c.tempo_input && !c.retime_source)
    return bad("tempo_input needs retime_source (without it the frame index already carries the tempo)");
  if (c.dropout < 0 || c.dropout >= 1) return bad("dropout must be in [0, 1)");
  if (c.time_layers < 0 || c.joint_layers < 0 || c.cond_layers < 0 || c.dit_layers <= 0 || c.fusion_layers <= 0)
    return bad("layer counts must be >= 0 (dit_layers and fusion_layers >= 1)");
  if (c.max_frames < 2 || c.max_frames > 4096) return bad("max_frames must be in [2, 4096]");
  if (c.timesteps < 2 || c.timesteps > 10000) return bad("timesteps must be in [2, 10000]");
  if (!OneOf(c.similarity_on, {"fusion", "time"})) return bad("similarity_on must be fusion or time");
  if (!OneOf(c.joint_target, {"softdtw", "l2"})) return bad("joint_target must be softdtw or l2");
  if (!OneOf(c.sdtw_mode, {"raw", "divergence", "debiased"})) return bad("sdtw_mode must be raw, divergence or debiased");
  if (c.joint_head && c.architecture != Architecture::kFusion) return bad("joint_head needs the fusion architecture");
  if (c.source_residual && !c.retime_source)
    return bad("source_residual needs retime_source (the source on the target's time axis)");
  if (c.source_input && !c.retime_source)
    return bad("source_input needs retime_source (the source on the target's time axis)");
  if (c.source_gate && !c.source_input) return bad("source_gate needs source_input (the source on the target's time axis)");
  if (c.source_gate && c.prediction != diffusion::Prediction::kX0)
    return bad("source_gate needs prediction x0 (it adds a share of the source to the x0 estimate)");
  if (c.source_gate_max != std::numeric_limits<double>::infinity()) {  // set (NaN too: the range refuses it)
    if (!c.source_gate) return bad("source_gate_max needs source_gate");
    if (!(c.source_gate_max >= -1 && c.source_gate_max <= 10))
      return bad(absl::StrFormat("source_gate_max must be in [-1, 10], got %g", c.source_gate_max));
  }
  if (!OneOf(c.text.kind, {"learned", "clip"})) return bad(absl::StrFormat("text.kind '%s' is not learned or clip", c.text.kind));
  return absl::OkStatus();
}

std::string ModelConfigToJson(const ModelConfig& c) {
  json j = {{"name", c.name}, {"architecture", ArchitectureName(c.architecture)}, {"d_model", c.d_model}, {"heads", c.heads},
            {"ff_mult", c.ff_mult}, {"dropout", c.dropout}, {"time_layers", c.time_layers},
            {"joint_layers", c.joint_layers}, {"cond_layers", c.cond_layers}, {"fusion_layers", c.fusion_layers},
            {"dit_layers", c.dit_layers}, {"max_frames", c.max_frames}, {"relative_time", c.relative_time},
            {"target_on_source_time", c.target_on_source_time}, {"retime_source", c.retime_source},
            {"separator_text", c.separator_text}, {"source_residual", c.source_residual}, {"text", {{"kind", c.text.kind}, {"path", c.text.path}, {"hash", c.text.hash},
                      {"max_tokens", c.text.max_tokens}, {"width", c.text.width}, {"layers", c.text.layers},
                      {"heads", c.text.heads}, {"dropout", c.text.dropout}}},
            {"prediction", diffusion::PredictionName(c.prediction)}, {"timesteps", c.timesteps}, {"similarity_head", c.similarity_head},
            {"similarity_on", c.similarity_on}, {"joint_head", c.joint_head}, {"joint_target", c.joint_target},
            {"sdtw_mode", c.sdtw_mode}, {"lambda_sim", c.lambda_sim}, {"lambda_aux", c.lambda_aux},
            {"lambda_traj", c.lambda_traj}, {"guidance_text", c.guidance_text}, {"guidance_motion", c.guidance_motion}};
  // Absent means 0, so the configs of models without the head stay as they were.
  if (c.lambda_text_joints > 0) j["lambda_text_joints"] = c.lambda_text_joints;
  if (c.lambda_text_family > 0) j["lambda_text_family"] = c.lambda_text_family;  // likewise
  if (c.lambda_text_side > 0) j["lambda_text_side"] = c.lambda_text_side;        // likewise
  if (c.word_attention) j["word_attention"] = true;  // likewise: absent means off
  if (c.source_input) j["source_input"] = true;      // likewise
  if (c.source_gate) j["source_gate"] = true;        // likewise
  if (c.tempo_input) j["tempo_input"] = true;        // likewise
  if (c.lambda_length > 0) j["lambda_length"] = c.lambda_length;  // likewise: absent means 0
  if (std::isfinite(c.source_gate_max)) j["source_gate_max"] = c.source_gate_max;  // absent: unbounded
  return j.dump(2);
}

absl::StatusOr<ModelConfig> ParseModelConfig(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return absl::InvalidArgumentError("model config is not a JSON object");
  ModelConfig c;
  if (j.contains("preset")) {
    auto p = PresetConfig(j["preset"].get<std::string>());
    if (!p.ok()) return p.status();
    c = *p;
  }
  try {
    static const std::vector<std::string> kKnown = {
        "preset", "name", "architecture", "d_model", "heads", "ff_mult", "dropout", "time_layers", "joint_layers",
        "cond_layers", "fusion_layers", "dit_layers", "max_frames", "relative_time", "target_on_source_time", "retime_source", "separator_text", "source_residual", "text", "prediction", "timesteps",
        "similarity_head", "similarity_on", "joint_head", "joint_target", "sdtw_mode", "lambda_sim", "lambda_aux",
        "lambda_traj", "lambda_text_joints", "lambda_text_family", "lambda_text_side", "word_attention", "source_input", "source_gate", "source_gate_max", "tempo_input", "lambda_length", "guidance_text",
        "guidance_motion"};
    for (const auto& [key, value] : j.items())
      if (std::find(kKnown.begin(), kKnown.end(), key) == kKnown.end())
        return absl::InvalidArgumentError(absl::StrFormat("model config: unknown key '%s'", key));
    c.name = j.value("name", c.name);
    if (j.contains("architecture")) {
      absl::StatusOr<Architecture> a = ParseArchitecture(j["architecture"].get<std::string>());
      if (!a.ok()) return absl::InvalidArgumentError("model config: " + std::string(a.status().message()));
      c.architecture = *a;
    }
    c.d_model = j.value("d_model", c.d_model);
    c.heads = j.value("heads", c.heads);
    c.ff_mult = j.value("ff_mult", c.ff_mult);
    c.dropout = j.value("dropout", c.dropout);
    c.time_layers = j.value("time_layers", c.time_layers);
    c.joint_layers = j.value("joint_layers", c.joint_layers);
    c.cond_layers = j.value("cond_layers", c.cond_layers);
    c.fusion_layers = j.value("fusion_layers", c.fusion_layers);
    c.dit_layers = j.value("dit_layers", c.dit_layers);
    c.max_frames = j.value("max_frames", c.max_frames);
    c.relative_time = j.value("relative_time", c.relative_time);
    c.target_on_source_time = j.value("target_on_source_time", c.target_on_source_time);
    c.retime_source = j.value("retime_source", c.retime_source);
    c.separator_text = j.value("separator_text", c.separator_text);
    c.source_residual = j.value("source_residual", c.source_residual);
    c.source_input = j.value("source_input", c.source_input);
    c.source_gate = j.value("source_gate", c.source_gate);
    c.source_gate_max = j.value("source_gate_max", c.source_gate_max);
    if (j.contains("text")) {
      const auto& t = j["text"];
      c.text.kind = t.value("kind", c.text.kind);
      c.text.path = t.value("path", c.text.path);
      c.text.hash = t.value("hash", c.text.hash);
      c.text.dropout = t.value("dropout", c.text.dropout);
      c.text.max_tokens = t.value("max_tokens", c.text.max_tokens);
      c.text.width = t.value("width", c.text.width);
      c.text.layers = t.value("layers", c.text.layers);
      c.text.heads = t.value("heads", c.text.heads);
    }
    if (j.contains("prediction")) {
      const std::string name = j["prediction"].get<std::string>();
      if (name != "epsilon" && name != "x0")
        return absl::InvalidArgumentError(absl::StrFormat("model config: prediction '%s' is not epsilon or x0", name));
      c.prediction = *diffusion::ParsePrediction(name);
    }
    c.timesteps = j.value("timesteps", c.timesteps);
    c.similarity_head = j.value("similarity_head", c.similarity_head);
    c.similarity_on = j.value("similarity_on", c.similarity_on);
    c.joint_head = j.value("joint_head", c.joint_head);
    c.joint_target = j.value("joint_target", c.joint_target);
    c.sdtw_mode = j.value("sdtw_mode", c.sdtw_mode);
    c.lambda_sim = j.value("lambda_sim", c.lambda_sim);
    c.lambda_aux = j.value("lambda_aux", c.lambda_aux);
    c.lambda_traj = j.value("lambda_traj", c.lambda_traj);
    c.lambda_text_joints = j.value("lambda_text_joints", c.lambda_text_joints);
    c.lambda_text_family = j.value("lambda_text_family", c.lambda_text_family);
    c.lambda_text_side = j.value("lambda_text_side", c.lambda_text_side);
    c.word_attention = j.value("word_attention", c.word_attention);
    c.tempo_input = j.value("tempo_input", c.tempo_input);
    c.lambda_length = j.value("lambda_length", c.lambda_length);
    c.guidance_text = j.value("guidance_text", c.guidance_text);
    c.guidance_motion = j.value("guidance_motion", c.guidance_motion);
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrFormat("model config: %s", e.what()));
  }
  if (absl::Status s = ValidateModelConfig(c); !s.ok()) return s;
  return c;
}

absl::StatusOr<ModelConfig> LoadModelConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrFormat("cannot open model config '%s'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  auto c = ParseModelConfig(ss.str());
  if (!c.ok()) return absl::Status(c.status().code(), absl::StrFormat("%s: %s", path, c.status().message()));
  return c;
}

}  // namespace motionedit::nn
