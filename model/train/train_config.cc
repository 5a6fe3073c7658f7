#include "model/train/train_config.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "model/io/npy.h"

namespace motionedit::train {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// Makes a path from the config file absolute against the config's folder.
using Resolver = std::function<std::string(const std::string&)>;

// One key of the config file: how its value is read (paths resolved by
// `resolve`) and written back. "model" is not in the table (it has three
// forms); every other key is.
struct Field {
  const char* key;
  std::function<void(const json&, const Resolver& resolve, TrainConfig&)> read;
  std::function<void(const TrainConfig&, json&)> write;
};

template <typename T>
Field Value(const char* key, T TrainConfig::*member) {
  return {key, [member](const json& v, const auto&, TrainConfig& c) { c.*member = v.get<T>(); },
          [key, member](const TrainConfig& c, json& j) { j[key] = c.*member; }};
}

// A path relative to the config's folder; not written when empty.
Field Path(const char* key, std::string TrainConfig::*member) {
  return {key,
          [member](const json& v, const auto& resolve, TrainConfig& c) {
            c.*member = resolve(v.get<std::string>());
          },
          [key, member](const TrainConfig& c, json& j) {
            if (!(c.*member).empty()) j[key] = c.*member;
          }};
}

constexpr std::pair<LrSchedule, const char*> kSchedules[] = {{LrSchedule::kConstant, "constant"},
                                                             {LrSchedule::kCosine, "cosine"}};

Field Schedule() {
  return {"lr_schedule",
          [](const json& v, const auto&, TrainConfig& c) {
            const std::string name = v.get<std::string>();
            for (const auto& [schedule, n] : kSchedules)
              if (name == n) {
                c.lr_schedule = schedule;
                return;
              }
            throw std::invalid_argument(absl::StrFormat("unknown lr_schedule '%s' (constant or cosine)", name));
          },
          [](const TrainConfig& c, json& j) {
            for (const auto& [schedule, n] : kSchedules)
              if (c.lr_schedule == schedule) j["lr_schedule"] = n;
          }};
}

const std::vector<Field>& Fields() {
  using C = TrainConfig;
  static const std::vector<Field>* const kFields = new std::vector<Field>{
      Path("dataset", &C::dataset),
      Value("batch_size", &C::batch_size),
      Value("steps", &C::steps),
      Value("stop_after", &C::stop_after),
      Value("epochs", &C::epochs),
      Value("lr", &C::lr),
      Value("weight_decay", &C::weight_decay),
      Value("grad_clip", &C::grad_clip),
      Value("ema", &C::ema),
      Value("checkpoint_every", &C::checkpoint_every),
      Value("log_every", &C::log_every),
      Value("seed", &C::seed),
      Value("threads", &C::threads),
      Value("device", &C::device),
      Value("drop_source", &C::drop_source),
      Value("drop_text", &C::drop_text),
      Value("drop_both", &C::drop_both),
      Value("bucket_by_length", &C::bucket_by_length),
      Path("init_from", &C::init_from),
      Value("warmup_steps", &C::warmup_steps),
      Schedule(),
      Value("lr_final", &C::lr_final),
      Value("word_dropout", &C::word_dropout),
      Value("family_repeat", &C::family_repeat),
      Value("lr_scale", &C::lr_scale),
      Value("root_weight", &C::root_weight),
      Value("heading_weight", &C::heading_weight),
      Value("lambda_heading", &C::lambda_heading),
      Value("lambda_velocity", &C::lambda_velocity),
      Value("edit_weight", &C::edit_weight),
      Value("edit_threshold", &C::edit_threshold),
  };
  return *kFields;
}

absl::StatusOr<nn::ModelConfig> ReadModel(const json& v, const Resolver& resolve) {
  absl::StatusOr<nn::ModelConfig> m;
  if (v.is_object()) {
    m = nn::ParseModelConfig(v.dump());
  } else if (v.is_string()) {
    m = nn::PresetConfig(v.get<std::string>());
    if (!m.ok()) m = nn::LoadModelConfig(resolve(v.get<std::string>()));
  } else {
    return absl::InvalidArgumentError("training config: 'model' must be an object, a preset or a path");
  }
  if (!m.ok()) return absl::InvalidArgumentError(absl::StrCat("training config: model: ", m.status().message()));
  m->text.path = resolve(m->text.path);  // a word table or CLIP folder next to the config
  return m;
}

absl::Status Validate(const TrainConfig& c) {
  auto bad = [](const std::string& what) { return absl::InvalidArgumentError(absl::StrCat("training config: ", what)); };
  if (c.batch_size < 1) return bad("batch_size must be >= 1");
  if (c.steps < 0) return bad("steps must be >= 0");
  if (c.stop_after < 0 || c.stop_after > c.steps) return bad("stop_after must be in [0, steps] (0 = steps)");
  if (c.lr <= 0) return bad("lr must be > 0");
  if (c.ema < 0 || c.ema >= 1) return bad("ema must be in [0, 1)");
  if (c.warmup_steps < 0) return bad("warmup_steps must be >= 0");
  if (c.lr_final < 0 || c.lr_final >= c.lr) return bad("lr_final must be in [0, lr)");
  if (c.word_dropout < 0 || c.word_dropout >= 1) return bad("word_dropout must be in [0, 1)");
  if (!(c.root_weight > 0)) return bad("root_weight must be > 0");
  if (!(c.heading_weight > 0)) return bad("heading_weight must be > 0");
  if (!(c.lambda_heading >= 0)) return bad("lambda_heading must be >= 0");
  if (!(c.lambda_velocity >= 0)) return bad("lambda_velocity must be >= 0");
  if (!(c.edit_weight > 0)) return bad("edit_weight must be > 0");
  if (!(c.edit_threshold > 0)) return bad("edit_threshold must be > 0");
  if (c.edit_weight != 1.0 && !c.model.retime_source)
    return bad("edit_weight needs model.retime_source (the source on the target's frames, to see what the edit changes)");
  for (const auto& [family, repeat] : c.family_repeat)
    if (repeat < 1) return bad(absl::StrFormat("family_repeat['%s'] must be >= 1", family));
  for (const auto& [prefix, scale] : c.lr_scale) {
    if (prefix.empty()) return bad("lr_scale: a prefix must not be empty");
    if (!(scale > 0)) return bad(absl::StrFormat("lr_scale['%s'] must be > 0", prefix));
  }
  if (c.checkpoint_every < 1 || c.log_every < 1) return bad("checkpoint_every and log_every must be >= 1");
  if (c.device != "cpu" && c.device != "cuda") return bad(absl::StrFormat("unknown device '%s'", c.device));
  if (c.drop_source < 0 || c.drop_text < 0 || c.drop_both < 0 || c.drop_source + c.drop_text + c.drop_both > 1)
    return bad("dropout rates must be >= 0 and sum to <= 1");
  return absl::OkStatus();
}

}  // namespace

double ScheduledLearningRate(const TrainConfig& c, int64_t step) {
  if (c.warmup_steps > 0 && step < c.warmup_steps)
    return c.lr * static_cast<double>(step) / static_cast<double>(c.warmup_steps);
  if (c.lr_schedule != LrSchedule::kCosine || c.steps <= c.warmup_steps) return c.lr;
  const double t = std::clamp(static_cast<double>(step - c.warmup_steps) / static_cast<double>(c.steps - c.warmup_steps), 0.0, 1.0);
  return c.lr_final + (c.lr - c.lr_final) * 0.5 * (1.0 + std::cos(M_PI * t));
}

absl::StatusOr<TrainConfig> ParseTrainConfig(const std::string& json_text, const std::string& base_dir) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("training config: invalid JSON: ", e.what()));
  }
  if (!j.is_object()) return absl::InvalidArgumentError("training config: expected a JSON object");
  const Resolver resolve = [&](const std::string& p) {
    if (p.empty() || base_dir.empty() || fs::path(p).is_absolute()) return p;
    return (fs::path(base_dir) / p).string();
  };
  TrainConfig c;
  bool have_model = false;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    if (k == "model") {
      absl::StatusOr<nn::ModelConfig> m = ReadModel(it.value(), resolve);
      if (!m.ok()) return m.status();
      c.model = *std::move(m);
      have_model = true;
      continue;
    }
    const auto& fields = Fields();
    const auto f = std::find_if(fields.begin(), fields.end(), [&](const Field& x) { return k == x.key; });
    if (f == fields.end()) return absl::InvalidArgumentError(absl::StrFormat("training config: unknown key '%s'", k));
    try {
      f->read(it.value(), resolve, c);
    } catch (const json::exception& e) {
      return absl::InvalidArgumentError(absl::StrFormat("training config: '%s': wrong value type: %s", k, e.what()));
    } catch (const std::invalid_argument& e) {
      return absl::InvalidArgumentError(absl::StrCat("training config: ", e.what()));
    }
  }
  if (!have_model) {
    auto m = nn::PresetConfig("small");
    if (!m.ok()) return m.status();
    c.model = *m;
  }
  if (absl::Status s = Validate(c); !s.ok()) return s;
  return c;
}

absl::StatusOr<TrainConfig> LoadTrainConfig(const std::string& path) {
  absl::StatusOr<std::string> text = io::ReadFileBytes(path);
  if (!text.ok()) return text.status();
  return ParseTrainConfig(*text, fs::path(path).parent_path().string());
}

std::string TrainConfigToJson(const TrainConfig& c) {
  json j;
  j["model"] = json::parse(nn::ModelConfigToJson(c.model));
  for (const Field& f : Fields()) f.write(c, j);
  return j.dump(2);
}

}  // namespace motionedit::train
