#include "model/train/trainer.h"

#include "model/train/loss_plot.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

#include <nlohmann/json.hpp>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "model/data/edits.h"
#include "model/data/retime_source.h"
#include "model/diffusion/sampler.h"
#include "model/motion/features.h"
#include "model/io/npy.h"
#include "model/nn/checkpoint.h"
#include "model/train/losses.h"
#include "model/train/word_dropout.h"

namespace motionedit::train {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr const char* kStateFormat = "motionedit-trainer-state";
// The heading-change channels [9:15] (a 6D each frame; features.h).
constexpr int kHeadingDims = motion::kLocalRotOffset - motion::kHeadingDeltaOffset;
constexpr size_t kHistoryTail = 100;

// The loss terms a run may lack, in log order: the JSON key, the plot's
// label, the LossTerms tensor (undefined when absent) and the StepLog value
// (-1 when absent).
struct OptionalTerm {
  const char* key;
  const char* label;
  torch::Tensor LossTerms::*term;
  double StepLog::*log;
};
const OptionalTerm kOptionalTerms[] = {
    {"similarity", "similarity", &LossTerms::similarity, &StepLog::similarity},
    {"aux", "aux", &LossTerms::aux, &StepLog::aux},
    {"trajectory", "trajectory", &LossTerms::trajectory, &StepLog::trajectory},
    {"heading", "summed heading", &LossTerms::heading, &StepLog::heading},
    {"velocity", "velocity", &LossTerms::velocity, &StepLog::velocity},
    {"text_joints", "text joints", &LossTerms::text_joints, &StepLog::text_joints},
    {"text_family", "text family", &LossTerms::text_family, &StepLog::text_family},
    {"text_side", "text side", &LossTerms::text_side, &StepLog::text_side},
    {"length", "length", &LossTerms::length, &StepLog::length},
};

nlohmann::ordered_json LogToJsonObject(const StepLog& l) {
  nlohmann::ordered_json j;
  j["step"] = l.step;
  j["epoch"] = l.epoch;
  j["loss"] = l.loss;
  j["diffusion"] = l.diffusion;
  for (const OptionalTerm& o : kOptionalTerms)
    if (l.*o.log >= 0) j[o.key] = l.*o.log;
  j["lr"] = l.lr;
  j["samples_per_s"] = l.samples_per_s;
  j["elapsed_s"] = l.elapsed_s;
  return j;
}

StepLog LogFromJson(const json& j) {
  StepLog l;
  l.step = j.value("step", int64_t{0});
  l.epoch = j.value("epoch", int64_t{0});
  l.loss = j.value("loss", 0.0);
  l.diffusion = j.value("diffusion", 0.0);
  for (const OptionalTerm& o : kOptionalTerms) l.*o.log = j.value(o.key, -1.0);
  l.lr = j.value("lr", 0.0);
  l.samples_per_s = j.value("samples_per_s", 0.0);
  l.elapsed_s = j.value("elapsed_s", 0.0);
  return l;
}

}  // namespace

std::string StepLogToJson(const StepLog& log) { return LogToJsonObject(log).dump(); }

Trainer::~Trainer() = default;

absl::StatusOr<std::unique_ptr<Trainer>> Trainer::Create(const TrainConfig& config, const TrainerOptions& options) {
  if (options.out_dir.empty()) return absl::InvalidArgumentError("trainer: no output directory");
  if (absl::Status s = nn::ValidateModelConfig(config.model); !s.ok()) return s;
  std::unique_ptr<Trainer> t(new Trainer());
  t->config_ = config;
  t->options_ = options;
  if (config.device == "cuda") {
    if (!torch::cuda::is_available()) return absl::FailedPreconditionError("--device cuda: CUDA is not available");
    t->device_ = torch::Device(torch::kCUDA);
  }
  // 0 = automatic: as the engine (EngineOptions::threads): 1 on the CPU, where
  // OpenBLAS already uses every core inside the matrix products.
  const int threads = config.threads > 0 ? config.threads
                      : config.device == "cuda" ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))
                                                : 1;
  at::set_num_threads(threads);

  auto ds = data::Dataset::Load(config.dataset);
  if (!ds.ok()) return ds.status();
  t->dataset_ = std::make_unique<data::Dataset>(std::move(*ds));
  t->train_ = t->dataset_->Split("train");
  if (t->train_.empty()) return absl::FailedPreconditionError(absl::StrFormat("dataset %s has no train split", config.dataset));
  for (size_t i : t->train_) {
    const auto& info = t->dataset_->info(i);
    if (info.source_frames > config.model.max_frames || info.target_frames > config.model.max_frames)
      return absl::FailedPreconditionError(absl::StrFormat(
          "sample '%s' has %d/%d frames, more than the model's max_frames %d", info.id, info.source_frames,
          info.target_frames, config.model.max_frames));
  }
  if (absl::Status s = t->RepeatFamilies(); !s.ok()) return s;
  auto stats = data::ComputeFeatureStats(*t->dataset_, "train");
  if (!stats.ok()) return stats.status();
  t->stats_ = *stats;
  auto mode = softdtw::ParseTargetMode(config.model.sdtw_mode);
  if (!mode.ok()) return mode.status();
  t->mode_ = *mode;
  const bool joint = config.model.architecture == nn::Architecture::kFusion && config.model.joint_head;
  if (joint && config.model.joint_target != "l2") {
    if (!t->dataset_->has_softdtw())
      return absl::FailedPreconditionError(absl::StrFormat(
          "dataset %s has no Soft-DTW targets (needed by the joint head; run `motionedit-train data targets`)",
          config.dataset));
    auto ts = data::ComputeTargetStats(*t->dataset_, config.model.sdtw_mode, "train", config.model.retime_source);
    if (!ts.ok()) return ts.status();
    t->target_stats_ = std::make_unique<data::TargetStats>(*ts);
  }
  if (config.model.similarity_head && config.model.architecture != nn::Architecture::kTmed && !t->dataset_->has_labels())
    return absl::FailedPreconditionError(
        absl::StrFormat("dataset %s has no frame labels (needed by the similarity head)", config.dataset));
  for (const auto& [weight, name] : {std::pair{config.model.lambda_text_joints, "lambda_text_joints"},
                                      std::pair{config.model.lambda_text_side, "lambda_text_side"}})
    if (weight > 0 && !t->dataset_->has_labels())
      return absl::FailedPreconditionError(
          absl::StrFormat("dataset %s has no changed-joint labels (needed by %s)", config.dataset, name));
  t->prediction_ = config.model.prediction;
  diffusion::ScheduleOptions so;
  so.num_timesteps = config.model.timesteps;
  auto sched = diffusion::Schedule::Create(so);
  if (!sched.ok()) return sched.status();
  t->schedule_ = *sched;
  // Statistics of the channels [begin, begin + count) on frame 0 or on later
  // frames: the translation channels' (both) and the heading channels'.
  const auto channel_stat = [&t](double (data::FeatureStats::*stat)(int, int) const, int frame, int begin, int count) {
    std::vector<float> v;
    for (int d = begin; d < begin + count; ++d) v.push_back(static_cast<float>((t->stats_.*stat)(frame, d)));
    return torch::tensor(v).to(t->device_);
  };
  t->root_mean_first_ = channel_stat(&data::FeatureStats::Mean, 0, 0, data::kTranslationDims);
  t->root_std_first_ = channel_stat(&data::FeatureStats::Std, 0, 0, data::kTranslationDims);
  t->root_mean_ = channel_stat(&data::FeatureStats::Mean, 1, 0, data::kTranslationDims);
  t->root_std_ = channel_stat(&data::FeatureStats::Std, 1, 0, data::kTranslationDims);
  t->heading_mean_ = channel_stat(&data::FeatureStats::Mean, 1, motion::kHeadingDeltaOffset, kHeadingDims);
  t->heading_std_ = channel_stat(&data::FeatureStats::Std, 1, motion::kHeadingDeltaOffset, kHeadingDims);
  if (config.root_weight != 1.0 || config.heading_weight != 1.0) {
    torch::Tensor w = torch::ones({motion::kFeatureDims});
    w.narrow(0, motion::kTransDeltaOffset, data::kTranslationDims).fill_(config.root_weight);
    w.narrow(0, motion::kHeadingDeltaOffset, kHeadingDims).fill_(config.heading_weight);
    t->diffusion_weight_ = w.to(t->device_);
  }

  torch::manual_seed(MixSeed(config.seed, 0xC0FFEE));
  auto model = options.text_encoder ? nn::MakeEditModel(config.model, options.text_encoder)
                                    : nn::MakeEditModel(config.model);
  if (!model.ok()) return model.status();
  t->model_ = *model;
  const bool has_state = fs::exists(fs::path(options.out_dir) / "latest");
  if (!config.init_from.empty() && !(has_state && options.resume)) {
    if (absl::Status s = t->InitFrom(config.init_from); !s.ok()) return s;
  }
  t->model_->to(t->device_);
  for (const auto& item : t->model_->named_parameters(/*recurse=*/true)) {
    if (!item.value().requires_grad()) continue;
    t->param_names_.push_back(item.key());
    t->params_.push_back(item.value());
  }
  torch::optim::AdamWOptions opt(config.lr);
  opt.weight_decay(config.weight_decay);
  // One optimizer group per learning-rate multiplier (lr_scale), group 0 at
  // 1; without lr_scale the one group of every parameter, as before.
  t->group_scale_ = {1.0};
  std::vector<std::vector<torch::Tensor>> groups(1);
  for (size_t i = 0; i < t->params_.size(); ++i) {
    double scale = 1.0;
    size_t longest = 0;
    for (const auto& [prefix, s] : config.lr_scale)
      if (prefix.size() > longest && absl::StartsWith(t->param_names_[i], prefix)) scale = s, longest = prefix.size();
    const auto it = std::find(t->group_scale_.begin(), t->group_scale_.end(), scale);
    const size_t g = static_cast<size_t>(it - t->group_scale_.begin());
    if (it == t->group_scale_.end()) {
      t->group_scale_.push_back(scale);
      groups.emplace_back();
    }
    groups[g].push_back(t->params_[i]);
  }
  std::vector<torch::optim::OptimizerParamGroup> param_groups;
  std::vector<double> scales;
  for (size_t g = 0; g < groups.size(); ++g) {
    if (groups[g].empty()) continue;  // every parameter matched a prefix
    param_groups.emplace_back(std::move(groups[g]), std::make_unique<torch::optim::AdamWOptions>(opt));
    scales.push_back(t->group_scale_[g]);
  }
  t->group_scale_ = std::move(scales);
  t->optimizer_ = std::make_unique<torch::optim::AdamW>(std::move(param_groups), opt);
  if (config.ema > 0) {
    torch::NoGradGuard ng;
    for (const auto& p : t->params_) t->ema_.push_back(p.detach().clone());
  }
  t->order_ = t->EpochOrder(0);

  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) return absl::InternalError(absl::StrFormat("cannot create %s: %s", options.out_dir, ec.message()));
  if (has_state && !options.resume)
    return absl::AlreadyExistsError(
        absl::StrFormat("%s already holds a training run; pass --resume to continue it", options.out_dir));
  if (has_state) {
    if (absl::Status s = t->Restore(); !s.ok()) return s;
  } else {
    std::ofstream(fs::path(options.out_dir) / "train_log.jsonl", std::ios::trunc);
  }
  if (absl::Status s = io::WriteFileBytesAtomic((fs::path(options.out_dir) / "train_config.json").string(),
                                       TrainConfigToJson(config) + "\n");
      !s.ok())
    return s;
  t->start_ = std::chrono::steady_clock::now();
  return t;
}

absl::Status Trainer::InitFrom(const std::string& dir) {
  auto ck = options_.text_encoder ? nn::LoadCheckpoint(dir, options_.text_encoder) : nn::LoadCheckpoint(dir);
  if (!ck.ok()) return absl::Status(ck.status().code(), absl::StrCat("init_from: ", ck.status().message()));
  const auto from = nn::CheckpointTensors(ck->model);
  auto to = nn::CheckpointTensors(model_);
  auto shape = [](const torch::Tensor& t) {
    std::ostringstream o;
    o << t.sizes();
    return o.str();
  };
  // The parts a model may have that its checkpoint lacks: each starts as a
  // no-op (relative time, word attention and source input project from zero)
  // (and the tempo MLP's output) or is a head the sampler never reads (text
  // joints, family, side; the length head picks a length only), so the
  // start computes what the checkpoint computed. A part's tensors are new
  // only where the checkpoint's config is without it.
  const nn::ModelConfig &now = config_.model, &was = ck->model->config();
  const auto prefix = [](std::string p) { return [p](const std::string& n) { return absl::StartsWith(n, p); }; };
  const std::vector<std::pair<bool, std::function<bool(const std::string&)>>> parts = {
      {now.word_attention && !was.word_attention,
       [](const std::string& n) {
         return n == "null_word" || absl::StartsWith(n, "word_proj.") || absl::StartsWith(n, "word_attn.");
       }},
      {now.relative_time && !was.relative_time, [](const std::string& n) { return absl::StrContains(n, ".rel_time."); }},
      {now.lambda_text_joints > 0 && !(was.lambda_text_joints > 0), prefix("text_joints.")},
      {now.lambda_text_family > 0 && !(was.lambda_text_family > 0), prefix("text_family.")},
      {now.source_input && !was.source_input, prefix("source_in.")},
      {now.source_gate && !was.source_gate, prefix("source_gate.")},
      {now.lambda_text_side > 0 && !(was.lambda_text_side > 0), prefix("text_side.")},
      {now.tempo_input && !was.tempo_input,
       [](const std::string& n) { return absl::StartsWith(n, "tempo_in.") || absl::StartsWith(n, "tempo_out."); }},
      {now.lambda_length > 0 && !(was.lambda_length > 0), prefix("text_length.")},
  };
  const auto is_new_part = [&parts](const std::string& name) {
    return std::any_of(parts.begin(), parts.end(), [&name](const auto& p) { return p.first && p.second(name); });
  };
  // The parts a checkpoint may have that its model lacks: the separator's
  // text projection, when a fine-tune turns `separator_text` off (the paired
  // run of docs/model.md, "DiT"). Its tensors are left behind; the separator
  // keeps its learned token.
  const auto is_dropped_part = [&](const std::string& name) {
    return was.separator_text && !now.separator_text && absl::StartsWith(name, "sep_text.");
  };
  std::vector<std::string> added, dropped;
  for (const auto& [name, tensor] : from)
    if (!to.count(name) && is_dropped_part(name)) dropped.push_back(name);
  for (const auto& [name, tensor] : to) {
    auto it = from.find(name);
    if (it == from.end() && is_new_part(name)) {
      added.push_back(name);
      continue;
    }
    if (it == from.end())
      return absl::FailedPreconditionError(
          absl::StrFormat("init_from %s: the checkpoint has no tensor '%s' (another architecture?)", dir, name));
    if (it->second.sizes() != tensor.sizes())
      return absl::FailedPreconditionError(absl::StrFormat(
          "init_from %s: tensor '%s' is %s there, %s in this model", dir, name,
          shape(it->second), shape(tensor)));
  }
  if (from.size() - dropped.size() + added.size() != to.size())
    return absl::FailedPreconditionError(
        absl::StrFormat("init_from %s: the checkpoint has %d tensors, this model %d", dir, from.size(), to.size()));
  // A source-residual model started from a plain one predicts target −
  // source, not the target: its output layer starts at zero ("no change", as
  // a new model's does) instead of the plain model's target.
  const bool reset_out = config_.model.source_residual && !ck->model->config().source_residual;
  torch::NoGradGuard ng;
  for (auto& [name, tensor] : to) {
    if (reset_out && absl::StartsWith(name, "out.")) {
      tensor.zero_();
      continue;
    }
    if (auto it = from.find(name); it != from.end()) tensor.copy_(it->second);
  }
  if (reset_out)
    std::cerr << "init_from " << dir << ": a plain checkpoint for a source_residual model; the output layer starts at zero\n";
  if (!dropped.empty())
    std::cerr << "init_from " << dir << ": " << dropped.size()
              << " tensors are left behind (separator_text is off here): " << absl::StrJoin(dropped, ", ") << "\n";
  if (!added.empty())
    std::cerr << "init_from " << dir << ": " << added.size()
              << " tensors are new (relative-time, word-attention, source-input, source-gate and tempo-output "
                 "projections start at zero, the tempo input and the text heads as drawn): "
              << absl::StrJoin(added, ", ") << "\n";
  return absl::OkStatus();
}

absl::Status Trainer::RepeatFamilies() {
  if (config_.family_repeat.empty()) return absl::OkStatus();
  std::set<std::string> found;  // the named families that have train triplets
  std::vector<size_t> repeated;
  for (size_t i : train_) {
    const auto it = config_.family_repeat.find(dataset_->info(i).family);
    const int n = it == config_.family_repeat.end() ? 1 : it->second;
    if (it != config_.family_repeat.end()) found.insert(it->first);
    repeated.insert(repeated.end(), static_cast<size_t>(n), i);
  }
  for (const auto& [family, repeat] : config_.family_repeat)
    if (found.count(family) == 0)
      return absl::InvalidArgumentError(
          absl::StrFormat("training config: family_repeat names '%s', a family with no train triplet in %s", family,
                          config_.dataset));
  train_ = std::move(repeated);
  return absl::OkStatus();
}

std::vector<size_t> Trainer::EpochOrder(int64_t epoch) const {
  std::vector<size_t> order = train_;
  std::mt19937_64 rng(MixSeed(config_.seed ^ 0x5eedda7aULL, static_cast<uint64_t>(epoch)));
  for (size_t i = order.size(); i > 1; --i) {
    const size_t j = static_cast<size_t>(rng() % i);
    std::swap(order[i - 1], order[j]);
  }
  if (!config_.bucket_by_length) return order;
  const size_t b = static_cast<size_t>(config_.batch_size), window = b * kBucketWindow;
  auto length = [this](size_t i) {
    const data::SampleInfo& info = dataset_->info(i);
    return std::max(info.source_frames, info.target_frames);
  };
  for (size_t start = 0; start < order.size(); start += window)
    std::stable_sort(order.begin() + start, order.begin() + std::min(order.size(), start + window),
                     [&](size_t a, size_t c) { return length(a) < length(c); });
  const size_t full = order.size() / b;  // whole batches; a smaller remainder stays last
  std::vector<size_t> batches(full);
  for (size_t i = 0; i < full; ++i) batches[i] = i;
  for (size_t i = full; i > 1; --i) std::swap(batches[i - 1], batches[static_cast<size_t>(rng() % i)]);
  std::vector<size_t> bucketed;
  bucketed.reserve(order.size());
  for (size_t k : batches) bucketed.insert(bucketed.end(), order.begin() + k * b, order.begin() + (k + 1) * b);
  bucketed.insert(bucketed.end(), order.begin() + full * b, order.end());
  return bucketed;
}

absl::StatusOr<data::Batch> Trainer::NextBatch() {
  std::vector<data::Triplet> items;
  items.reserve(config_.batch_size);
  while (static_cast<int>(items.size()) < config_.batch_size) {
    if (position_ >= static_cast<int64_t>(order_.size())) {
      if (config_.bucket_by_length && !items.empty()) break;  // the epoch's last, smaller batch
      ++epoch_;
      position_ = 0;
      order_ = EpochOrder(epoch_);
    }
    items.push_back(dataset_->Get(order_[position_++]));
    if (config_.model.retime_source)
      if (absl::Status s = data::RetimeSourceToTarget(items.back(), dataset_->meta().softdtw_gamma); !s.ok()) return s;
  }
  if (position_ >= static_cast<int64_t>(order_.size())) {  // roll over: the epoch is complete
    ++epoch_;
    position_ = 0;
    order_ = EpochOrder(epoch_);
  }
  std::vector<const data::Triplet*> ptrs;
  for (const auto& it : items) ptrs.push_back(&it);
  data::BatchOptions bo;
  bo.feature_stats = &stats_;
  bo.target_stats = target_stats_.get();
  bo.mode = mode_;
  return data::Collate(ptrs, bo);
}

absl::StatusOr<LossTerms> Trainer::ComputeLoss(const data::Batch& batch, uint64_t step_seed) {
  at::Generator gen = diffusion::MakeGenerator(step_seed);
  const int64_t b = batch.source.size(0);
  const DropMasks drops = SampleConditionDropout(b, gen, config_.drop_source, config_.drop_text, config_.drop_both);
  const torch::Tensor t = schedule_->SampleTimesteps(b, gen).to(device_);
  const torch::Tensor eps =
      torch::randn(batch.target.sizes(), gen, torch::TensorOptions().dtype(torch::kFloat32)).to(device_);
  const torch::Tensor src = batch.source.to(device_), smask = batch.source_mask.to(device_);
  const torch::Tensor target = batch.target.to(device_), tmask = batch.target_mask.to(device_);
  // source_residual: the diffusion variable is target − source (the source is
  // on the target's time axis, so both have the same frames); padded frames 0.
  torch::Tensor x0 = target;
  if (config_.model.source_residual) {
    if (src.size(1) != target.size(1))
      return absl::InternalError(absl::StrFormat("source_residual: source has %d frames and target %d after retiming",
                                                 src.size(1), target.size(1)));
    x0 = (target - src) * tmask.unsqueeze(-1).to(target.dtype());
  }
  auto text = model_->EncodeTextStates(DropWords(batch.instructions, config_.word_dropout, MixSeed(step_seed, 0x770d)));
  if (!text.ok()) return text.status();
  const torch::Tensor drop_text = drops.drop_text.to(device_), drop_source = drops.drop_source.to(device_);
  nn::Condition cond = model_->EncodeCondition(src, smask, *text, drop_text, drop_source);
  const torch::Tensor tempo = batch.tempo.to(device_);
  // tempo_input: the pair's tempo, none where the source is dropped (as in
  // the null condition).
  if (config_.model.tempo_input) cond.tempo = torch::where(drop_source, torch::zeros_like(tempo), tempo);
  const torch::Tensor xt = schedule_->QSample(x0, t, eps);
  const torch::Tensor pred = model_->Denoise(xt, tmask, t, cond);
  LossTerms out;
  torch::Tensor weight = diffusion_weight_;
  if (config_.edit_weight != 1.0) {
    if (src.size(1) != target.size(1))
      return absl::InternalError(absl::StrFormat("edit_weight: source has %d frames and target %d after retiming",
                                                 src.size(1), target.size(1)));
    const torch::Tensor change = (target - src) * tmask.unsqueeze(-1).to(target.dtype());
    weight = EditElementWeight(change, config_.edit_weight, config_.edit_threshold);
    if (diffusion_weight_.defined()) weight = weight * diffusion_weight_.view({1, 1, -1});
  }
  out.diffusion = MaskedMse(pred, diffusion::TrainingTarget(prediction_, x0, eps), tmask, weight);
  out.total = out.diffusion;
  // The auxiliary heads learn from rows that see both conditions: a row
  // without its source or its instruction cannot say what the edit changes.
  const torch::Tensor keep = ~drop_source & ~drop_text;
  if (cond.similarity_logits.defined() && batch.similarity.defined() && batch.similarity.numel() > 0) {
    out.similarity = SimilarityLoss(cond.similarity_logits, batch.similarity, keep);
    out.total = out.total + config_.model.lambda_sim * out.similarity;
  }
  if (cond.joint_change.defined()) {
    torch::Tensor joint_target;
    if (config_.model.joint_target == "l2") {
      joint_target = PlainDistanceTargets(src, smask, target, tmask);
    } else {
      if (!batch.sdtw.defined() || batch.sdtw.numel() == 0)
        return absl::FailedPreconditionError("batch has no Soft-DTW targets for the joint head");
      joint_target = batch.sdtw;
    }
    out.aux = JointRegressionLoss(cond.joint_change, joint_target, keep);
    out.total = out.total + config_.model.lambda_aux * out.aux;
  }
  if (config_.model.lambda_text_joints > 0) {
    // From the instruction alone, so only rows that keep it count.
    out.text_joints = TextJointLoss(model_->TextJointLogits(text->pooled), batch.changed_joints.to(device_), ~drop_text);
    out.total = out.total + config_.model.lambda_text_joints * out.text_joints;
  }
  if (config_.model.lambda_text_family > 0) {
    // From the instruction alone, likewise.
    out.text_family = TextClassLoss(model_->TextFamilyLogits(text->pooled), batch.families, ~drop_text);
    out.total = out.total + config_.model.lambda_text_family * out.text_family;
  }
  if (config_.model.lambda_text_side > 0) {
    // Likewise; rows whose edit changes both sides or neither count nothing.
    out.text_side = TextClassLoss(model_->TextSideLogits(text->pooled), batch.sides, ~drop_text);
    out.total = out.total + config_.model.lambda_text_side * out.text_side;
  }
  if (config_.model.lambda_length > 0) {
    // From the instruction alone; a tempo edit that keeps its length (a walk
    // covering more ground) says nothing of the length the words ask for.
    const torch::Tensor fam = batch.families.to(device_);
    static const int64_t faster = data::EditFamilyIndex("faster").value_or(-2),
                         slower = data::EditFamilyIndex("slower").value_or(-2);
    const torch::Tensor tempo_family = (fam == faster) | (fam == slower);
    const torch::Tensor kept_length = tempo_family & (tempo.abs() < 1e-6);
    out.length = LengthLoss(model_->TextLengthLogRatio(text->pooled), tempo, ~drop_text & ~kept_length);
    out.total = out.total + config_.model.lambda_length * out.length;
  }
  if (config_.model.lambda_traj > 0 || config_.lambda_heading > 0 || config_.lambda_velocity > 0) {
    torch::Tensor x0_hat =
        prediction_ == diffusion::Prediction::kX0 ? pred : diffusion::X0FromEpsilon(*schedule_, xt, t, pred);
    if (config_.model.source_residual) x0_hat = x0_hat + src;
    if (config_.model.lambda_traj > 0) {
      out.trajectory = TrajectoryLoss(RootTranslation(x0_hat), RootTranslation(target), tmask);
      out.total = out.total + config_.model.lambda_traj * out.trajectory;
    }
    if (config_.lambda_heading > 0) {
      // The summed turn, rad^2: what decoding integrates into the heading.
      out.heading = TrajectoryLoss(HeadingChange(x0_hat), HeadingChange(target), tmask);
      out.total = out.total + config_.lambda_heading * out.heading;
    }
    if (config_.lambda_velocity > 0) {
      // The body channels [15:207]: local rotations and joint positions.
      const int64_t body = motion::kLocalRotOffset, dims = x0_hat.size(2) - body;
      out.velocity = VelocityLoss(x0_hat.narrow(2, body, dims), target.narrow(2, body, dims), tmask);
      out.total = out.total + config_.lambda_velocity * out.velocity;
    }
  }
  return out;
}

torch::Tensor Trainer::RootTranslation(const torch::Tensor& normalised) const {
  const torch::Tensor x = normalised.narrow(-1, 0, data::kTranslationDims);
  torch::Tensor raw = x * root_std_ + root_mean_;
  const torch::Tensor first = x.narrow(1, 0, 1) * root_std_first_ + root_mean_first_;
  return torch::cat({first, raw.narrow(1, 1, raw.size(1) - 1)}, 1);
}

torch::Tensor Trainer::HeadingChange(const torch::Tensor& normalised) const {
  const torch::Tensor x = normalised.narrow(-1, motion::kHeadingDeltaOffset, kHeadingDims);
  return HeadingChangeAngles(x * heading_std_ + heading_mean_);
}

void Trainer::UpdateEma() {
  if (ema_.empty()) return;
  torch::NoGradGuard ng;
  // Warm-up: the decay grows as (1 + s) / (10 + s) up to `ema`, so that early
  // checkpoints are not dominated by the initial weights (0.999^400 = 67%).
  const double s = static_cast<double>(step_ + 1);  // the step being taken
  const double d = std::min(config_.ema, (1 + s) / (10 + s));
  for (size_t i = 0; i < params_.size(); ++i) ema_[i].mul_(d).add_(params_[i].detach(), 1.0 - d);
}

absl::StatusOr<StepLog> Trainer::Step() {
  auto batch = NextBatch();
  if (!batch.ok()) return batch.status();
  const int64_t s = step_ + 1;
  const uint64_t seed = MixSeed(config_.seed, static_cast<uint64_t>(s));
  torch::manual_seed(seed);
  model_->train();
  const double lr = ScheduledLearningRate(config_, s);
  auto& groups = optimizer_->param_groups();
  for (size_t g = 0; g < groups.size(); ++g)
    static_cast<torch::optim::AdamWOptions&>(groups[g].options()).lr(lr * group_scale_[g]);
  optimizer_->zero_grad();
  auto loss = ComputeLoss(*batch, seed);
  if (!loss.ok()) return loss.status();
  if (!std::isfinite(loss->total.item<double>()))
    return absl::InternalError(absl::StrFormat("step %d: the loss is not finite", s));
  loss->total.backward();
  if (config_.grad_clip > 0) torch::nn::utils::clip_grad_norm_(params_, config_.grad_clip);
  optimizer_->step();
  UpdateEma();
  step_ = s;
  StepLog l;
  l.step = s;
  l.epoch = epoch_;
  l.loss = loss->total.item<double>();
  l.diffusion = loss->diffusion.item<double>();
  for (const OptionalTerm& o : kOptionalTerms)
    if (const torch::Tensor& term = (*loss).*o.term; term.defined()) l.*o.log = term.item<double>();
  l.lr = lr;
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  l.elapsed_s = elapsed_before_ + run_s;
  ++steps_this_run_;
  l.samples_per_s = run_s > 0 ? steps_this_run_ * config_.batch_size / run_s : 0;
  history_.push_back(l);
  if (s % config_.log_every == 0 || s == config_.steps) {
    std::ofstream log(fs::path(options_.out_dir) / "train_log.jsonl", std::ios::app);
    log << StepLogToJson(l) << "\n";
  }
  if (options_.on_step) options_.on_step(l);
  return l;
}

absl::Status Trainer::RunUntil(int64_t until_step) {
  until_step = std::min(until_step, config_.steps);
  while (step_ < until_step && !(config_.epochs > 0 && epoch_ >= config_.epochs)) {
    auto l = Step();
    if (!l.ok()) return l.status();
    if (step_ % config_.checkpoint_every == 0) {
      if (absl::Status s = Save(); !s.ok()) return s;
    }
    if (options_.stop_requested && options_.stop_requested()) {
      stopped_ = true;
      break;
    }
  }
  return absl::OkStatus();
}

absl::Status Trainer::Run() {
  if (absl::Status s = RunUntil(config_.stop_after > 0 ? config_.stop_after : config_.steps); !s.ok()) return s;
  if (!(saved_step_ == step_ && step_ > 0)) {  // else: just checkpointed
    if (absl::Status s = Save(); !s.ok()) return s;
  }
  if (absl::Status s = PlotHistory(); !s.ok()) return s;
  if (stopped_)
    return absl::CancelledError(absl::StrFormat("stopped at step %d of %d; checkpoint saved, continue with --resume",
                                                step_, config_.steps));
  return absl::OkStatus();
}

absl::Status Trainer::PlotHistory() const {
  // OUT/loss.png: every logged loss term against the step; a term the run
  // does not have (logged as -1) draws no curve.
  CurveSeries total{"total", {}}, diffusion{"diffusion", {}};
  std::vector<CurveSeries> optional;
  for (const OptionalTerm& o : kOptionalTerms) optional.push_back({o.label, {}});
  for (const StepLog& l : history_) {
    total.points.push_back({double(l.step), l.loss});
    diffusion.points.push_back({double(l.step), l.diffusion});
    for (size_t i = 0; i < optional.size(); ++i)
      if (l.*kOptionalTerms[i].log >= 0) optional[i].points.push_back({double(l.step), l.*kOptionalTerms[i].log});
  }
  if (total.points.empty()) return absl::OkStatus();
  std::vector<CurveSeries> series = {total, diffusion};
  for (CurveSeries& c : optional)
    if (!c.points.empty()) series.push_back(std::move(c));
  PlotOptions po;
  po.title = "training loss (" + config_.model.name + ")";
  return PlotCurves((fs::path(options_.out_dir) / "loss.png").string(), series, po);
}

absl::Status Trainer::Save() {
  const fs::path out(options_.out_dir);
  // 1. The model checkpoint (EMA weights when enabled).
  std::map<std::string, std::string> meta = {{"step", std::to_string(step_)},
                                             {"epoch", std::to_string(epoch_)},
                                             {"position", std::to_string(position_)},
                                             {"dataset", config_.dataset},
                                             {"weights", ema_.empty() ? "raw" : "ema"}};
  if (!config_.init_from.empty()) meta["init_from"] = config_.init_from;
  absl::Status saved;
  if (ema_.empty()) {
    saved = nn::SaveCheckpoint((out / "checkpoint").string(), model_, stats_, target_stats_.get(), meta);
  } else {
    torch::NoGradGuard ng;
    std::vector<torch::Tensor> raw;
    for (size_t i = 0; i < params_.size(); ++i) {
      raw.push_back(params_[i].detach().clone());
      params_[i].copy_(ema_[i]);
    }
    saved = nn::SaveCheckpoint((out / "checkpoint").string(), model_, stats_, target_stats_.get(), meta);
    for (size_t i = 0; i < params_.size(); ++i) params_[i].copy_(raw[i]);
  }
  if (!saved.ok()) return saved;

  // 2. The trainer state in a fresh directory, then the `latest` pointer.
  const std::string name = absl::StrCat("state-", step_);
  const fs::path tmp = out / absl::StrCat(name, ".tmp-", getpid());
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) return absl::InternalError(absl::StrFormat("cannot create %s: %s", tmp.string(), ec.message()));
  try {
    torch::serialize::OutputArchive params;
    for (size_t i = 0; i < params_.size(); ++i) {
      params.write(absl::StrCat("p", i), params_[i].detach().cpu());
      if (!ema_.empty()) params.write(absl::StrCat("e", i), ema_[i].cpu());
    }
    params.save_to((tmp / "params.pt").string());
    torch::save(*optimizer_, (tmp / "optimizer.pt").string());
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("cannot save the trainer state: ", e.what()));
  }
  json st;
  st["format"] = kStateFormat;
  st["version"] = 1;
  st["step"] = step_;
  st["epoch"] = epoch_;
  st["position"] = position_;
  st["seed"] = config_.seed;
  st["rng"] = "per-step generator and torch::manual_seed from Mix(seed, step); epoch order from Mix(seed, epoch)";
  st["batch_size"] = config_.batch_size;
  st["num_params"] = params_.size();
  st["ema"] = config_.ema;
  st["elapsed_s"] = elapsed_before_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  json tail = json::array();
  for (size_t i = history_.size() > kHistoryTail ? history_.size() - kHistoryTail : 0; i < history_.size(); ++i)
    tail.push_back(json::parse(StepLogToJson(history_[i])));
  st["history_tail"] = tail;
  {
    std::ofstream f(tmp / "trainer_state.json");
    f << st.dump(2) << "\n";
    if (!f) return absl::InternalError(absl::StrFormat("cannot write %s/trainer_state.json", tmp.string()));
  }
  fs::remove_all(out / name, ec);
  fs::rename(tmp, out / name, ec);
  if (ec) return absl::InternalError(absl::StrFormat("cannot rename %s: %s", tmp.string(), ec.message()));
  if (absl::Status s = io::WriteFileBytesAtomic((out / "latest").string(), name + "\n"); !s.ok()) return s;
  for (const auto& entry : fs::directory_iterator(out, ec)) {
    const std::string n = entry.path().filename().string();
    if (n.rfind("state-", 0) == 0 && n != name) fs::remove_all(entry.path(), ec);
  }
  saved_step_ = step_;
  return absl::OkStatus();
}

absl::Status Trainer::Restore() {
  const fs::path out(options_.out_dir);
  auto latest = io::ReadFileBytes((out / "latest").string());
  if (!latest.ok()) return latest.status();
  std::string name = *latest;
  while (!name.empty() && (name.back() == '\n' || name.back() == ' ')) name.pop_back();
  const fs::path dir = out / name;
  auto text = io::ReadFileBytes((dir / "trainer_state.json").string());
  if (!text.ok()) return text.status();
  try {
    const json st = json::parse(*text);
    if (st.value("format", "") != kStateFormat)
      return absl::InvalidArgumentError(absl::StrFormat("%s: not a trainer state", dir.string()));
    if (st.at("seed").get<uint64_t>() != config_.seed || st.at("batch_size").get<int>() != config_.batch_size)
      return absl::FailedPreconditionError(
          "resume: seed and batch_size must match the saved run (they define the data order)");
    if (st.at("num_params").get<size_t>() != params_.size())
      return absl::FailedPreconditionError("resume: the model does not match the saved run");
    // The normalisation defines what the weights mean: the statistics computed
    // now must be the ones the run was trained with.
    if (auto saved = data::ReadFeatureStats((out / "checkpoint" / "stats.safetensors").string()); saved.ok()) {
      bool same = saved->first_frame == stats_.first_frame;
      for (int d = 0; same && d < motion::kFeatureDims; ++d)
        same = std::abs(saved->mean[d] - stats_.mean[d]) <= 1e-6 * (1 + std::abs(stats_.mean[d])) &&
               std::abs(saved->std[d] - stats_.std[d]) <= 1e-6 * stats_.std[d];
      if (!same)
        return absl::FailedPreconditionError(
            "resume: the run's feature statistics differ from the ones computed now (another dataset, or an "
            "older statistics version): start a new run");
    }
    const bool had_ema = st.value("ema", 0.0) > 0;
    step_ = st.at("step").get<int64_t>();
    epoch_ = st.at("epoch").get<int64_t>();
    position_ = st.at("position").get<int64_t>();
    elapsed_before_ = st.value("elapsed_s", 0.0);
    order_ = EpochOrder(epoch_);
    // A run that turned bucketing on part-way through an epoch re-aligns to
    // the next batch boundary (skipping fewer than batch_size samples once).
    if (config_.bucket_by_length && position_ % config_.batch_size != 0)
      position_ = std::min<int64_t>(static_cast<int64_t>(order_.size()),
                                    (position_ / config_.batch_size + 1) * config_.batch_size);
    saved_step_ = step_;
    torch::serialize::InputArchive params;
    params.load_from((dir / "params.pt").string());
    torch::NoGradGuard ng;
    for (size_t i = 0; i < params_.size(); ++i) {
      torch::Tensor p;
      params.read(absl::StrCat("p", i), p);
      if (!p.sizes().equals(params_[i].sizes()))
        return absl::FailedPreconditionError(absl::StrFormat("resume: parameter '%s' has another shape", param_names_[i]));
      params_[i].copy_(p);
      if (!ema_.empty()) {
        if (had_ema) {
          torch::Tensor e;
          params.read(absl::StrCat("e", i), e);
          ema_[i].copy_(e);
        } else {
          ema_[i].copy_(params_[i]);
        }
      }
    }
    torch::load(*optimizer_, (dir / "optimizer.pt").string());
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrFormat("resume from %s: %s", dir.string(), e.what()));
  }
  // The log keeps the lines up to the restored step (later ones are redone).
  const std::string log_path = (out / "train_log.jsonl").string();
  std::string kept;
  {
    std::ifstream in(log_path);
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;
      try {
        StepLog l = LogFromJson(json::parse(line));
        if (l.step > step_) continue;
        history_.push_back(l);
      } catch (const std::exception&) {
        continue;  // a torn last line
      }
      kept += line + "\n";
    }
  }
  return io::WriteFileBytesAtomic(log_path, kept);
}

}  // namespace motionedit::train
