#include "model/engine/engine.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "model/data/retime_source.h"
#include "model/diffusion/guidance.h"
#include "model/engine/denoise_plan.h"
#include "model/engine/errors.h"
#include "model/engine/length_policy.h"
#include "model/motion/floor_contact.h"
#include "model/motion/kinematics.h"
#include "model/motion/resample.h"

namespace motionedit::engine {
namespace {

absl::Status Invalid(const std::string& msg) { return absl::InvalidArgumentError(msg); }

// The first line of an exception's message (LibTorch appends a C++ backtrace).
std::string FirstLine(const char* what) {
  std::string s(what ? what : "unknown error");
  return s.substr(0, s.find('\n'));
}

// Channels of a locked joint: the root's [0:15] (path, tilt, heading) or the
// joint's 6D local rotation. Joint positions [141:207] follow from these.
void MarkJoint(torch::Tensor& mask, int joint) {
  if (joint == 0) mask.narrow(1, 0, motion::kLocalRotOffset).fill_(true);
  else mask.narrow(1, motion::RotationChannel(joint, 0), 6).fill_(true);
}

// `c` with its tokens padded to `len` by masked zero tokens (a no-op in the
// denoiser's attention: masked keys get weight 0).
nn::Condition PadCondition(const nn::Condition& c, int64_t len) {
  const int64_t lc = c.tokens.size(1);
  if (lc >= len) return c;
  nn::Condition p = c;
  p.tokens = torch::cat({c.tokens, torch::zeros({c.tokens.size(0), len - lc, c.tokens.size(2)}, c.tokens.options())}, 1);
  p.mask = torch::cat({c.mask, torch::zeros({c.mask.size(0), len - lc}, c.mask.options())}, 1);
  return p;
}

}  // namespace

struct Engine::Slot {
  int64_t id = 0;
  EditRequest request;
  nn::Condition cond;     // rows: 0 = m (no text, source), 1 = tm (text, source)
  std::array<nn::Condition, 2> cond_rows;  // CPU chunks: cond's rows apart, padded (PadLength)
  torch::Tensor source;   // [Ns, 207] normalised
  // What the diffusion variable is for "the source unchanged" (strength < 1,
  // locks): the source, or zeros with source_residual, whose variable is
  // target − source and whose result adds `source` back (ToTarget).
  torch::Tensor anchor;   // [Nt, 207]
  torch::Tensor x;        // [Nt, 207] current state
  torch::Tensor lock;     // [Nt, 207] bool, or undefined
  std::unique_ptr<diffusion::Sampler> sampler;
  at::Generator gen;
  diffusion::GuidanceScales scales;
};

Engine::Engine(nn::Checkpoint checkpoint, const EngineOptions& options, torch::Device device,
               std::shared_ptr<const diffusion::Schedule> schedule)
    : checkpoint_(std::move(checkpoint)), options_(options), device_(device), schedule_(std::move(schedule)) {
  limits_ = options.limits;
  limits_.max_frames = options.limits.max_frames > 0 ? std::min(options.limits.max_frames, checkpoint_.config.max_frames)
                                                     : checkpoint_.config.max_frames;
  limits_.max_steps = std::min(options.limits.max_steps, schedule_->num_timesteps());
  description_ = {checkpoint_.config.name, nn::ArchitectureName(checkpoint_.config.architecture), nn::ModelConfigToJson(checkpoint_.config),
                  checkpoint_.config.guidance_text, checkpoint_.config.guidance_motion};
  auto opts = torch::TensorOptions().dtype(torch::kFloat);
  mean_ = torch::tensor(std::vector<double>(checkpoint_.stats.mean.begin(), checkpoint_.stats.mean.end()), opts.dtype(torch::kDouble))
              .to(device_, torch::kFloat);
  std_ = torch::tensor(std::vector<double>(checkpoint_.stats.std.begin(), checkpoint_.stats.std.end()), opts.dtype(torch::kDouble))
             .to(device_, torch::kFloat);
  const data::FeatureStats& st = checkpoint_.stats;
  if (st.first_frame) {
    first_mean_ = torch::tensor(std::vector<double>(st.first_mean.begin(), st.first_mean.end()), torch::kDouble)
                      .to(device_, torch::kFloat);
    first_std_ = torch::tensor(std::vector<double>(st.first_std.begin(), st.first_std.end()), torch::kDouble)
                     .to(device_, torch::kFloat);
  }
  torch::NoGradGuard no_grad;
  null_ = checkpoint_.model->NullCondition(1, 1);
  if (!device_.is_cuda() && options.cpu_chunks) {
    // CPU chunks (denoise_plan.h): rows padded to canonical lengths, one worker per core,
    // each matrix product on its worker's own thread.
    const int workers = options.cpu_workers > 0 ? options.cpu_workers
                                                : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    workers_ = std::make_unique<WorkerPool>(workers);
    SetBlasThreads(1);
    null_padded_ = PadCondition(null_, PadLength(null_.tokens.size(1)));
  }
}

Engine::~Engine() = default;

absl::StatusOr<std::unique_ptr<Engine>> Engine::Create(nn::Checkpoint checkpoint, const EngineOptions& options) {
  torch::Device device(torch::kCPU);
  if (options.device == "cuda") {
    if (!torch::cuda::is_available()) return absl::FailedPreconditionError("--device cuda: no CUDA device is available");
    device = torch::Device(torch::kCUDA);
  } else if (options.device != "cpu") {
    return Invalid(absl::StrFormat("unknown device '%s' (cpu or cuda)", options.device));
  }
  if (!checkpoint.model) return Invalid("Engine::Create needs a loaded model");
  auto schedule = diffusion::Schedule::Create({"squaredcos_cap_v2", checkpoint.config.timesteps});
  if (!schedule.ok()) return schedule.status();
  if (options.threads < 0) return Invalid("threads must be >= 0");
  if (options.chunk_rows < 0) return Invalid("chunk_rows must be >= 0");
  if (options.cpu_workers < 0) return Invalid("cpu_workers must be >= 0");
  const int auto_threads =
      device.is_cuda() ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : 1;
  at::set_num_threads(options.threads > 0 ? options.threads : auto_threads);
  checkpoint.model->to(device);
  checkpoint.model->eval();
  return std::unique_ptr<Engine>(new Engine(std::move(checkpoint), options, device, *schedule));
}

absl::StatusOr<int64_t> Engine::AddSlot(const EditRequest& r) {
  if (absl::Status s = ValidateRequest(r, limits_); !s.ok()) return s;
  torch::NoGradGuard no_grad;
  auto slot = std::make_unique<Slot>();
  slot->id = next_id_++;
  slot->request = r;
  auto& model = checkpoint_.model;
  absl::StatusOr<motionedit::text::TextStates> text;
  try {
    text = model->EncodeTextStates({r.instruction});
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrFormat("text encoder failed: %s", e.what()));
  }
  if (!text.ok()) return Invalid(absl::StrFormat("instruction: %s", text.status().message()));
  int64_t nt = r.target_frames > 0 ? r.target_frames : r.source.num_frames;
  // target_frames 0 and a length head: the length the instruction asks for
  // (length_policy.h); strength < 1 and locks stay on the source's frames.
  if (r.target_frames == 0 && !NeedsSourceFrames(r) && checkpoint_.config.lambda_length > 0) {
    const double log_ratio = model->TextLengthLogRatio(text->pooled).item<double>();
    nt = PolicyTargetFrames(log_ratio, r.source.num_frames, limits_.max_frames);
  }
  // retime_source: the model sees the source on the target's time axis.
  const motion::Features* source = &r.source;
  motion::Features retimed;
  if (checkpoint_.config.retime_source && nt != r.source.num_frames) {
    auto rt = motion::RetimeFeatures(r.source, static_cast<int>(nt), motion::Skeleton::Default());
    if (!rt.ok()) return Invalid(absl::StrFormat("source: %s", rt.status().message()));
    retimed = *std::move(rt);
    source = &retimed;
  }
  const int64_t ns = source->num_frames;
  if (checkpoint_.config.source_residual && ns != nt)  // ValidateModelConfig: source_residual needs retime_source
    return absl::InternalError(absl::StrFormat("source_residual: the source has %d frames, the target %d", ns, nt));
  auto raw = torch::from_blob(const_cast<float*>(source->data.data()), {ns, motion::kFeatureDims}, torch::kFloat)
                 .to(device_);
  slot->source = (raw - mean_) / std_;
  if (first_mean_.defined())  // frame 0's translation slot has statistics of its own
    slot->source[0].slice(0, 0, data::kTranslationDims) =
        (raw[0].slice(0, 0, data::kTranslationDims) - first_mean_) / first_std_;
  // The m and tm branches in one encoder call; the condition is computed once.
  auto src2 = slot->source.unsqueeze(0).expand({2, ns, motion::kFeatureDims});
  auto mask2 = torch::ones({2, ns}, torch::TensorOptions().dtype(torch::kBool).device(device_));
  auto drop_text = torch::tensor({true, false}, torch::TensorOptions().dtype(torch::kBool)).to(device_);
  motionedit::text::TextStates text2;
  text2.pooled = text->pooled.expand({2, -1});
  if (text->words.defined()) {
    text2.words = text->words.expand({2, -1, -1});
    text2.mask = text->mask.expand({2, -1});
  }
  slot->cond = model->EncodeCondition(src2, mask2, text2, drop_text, {});
  if (checkpoint_.config.tempo_input)  // both branches keep the source, so both read its tempo
    slot->cond.tempo = torch::full({2}, data::TempoLogRatio(r.source.num_frames, static_cast<int>(nt)),
                                   torch::TensorOptions().dtype(torch::kFloat).device(device_));
  if (workers_) {
    // CPU chunks: the m and tm rows, padded once, as the chunks take them every step.
    const nn::Condition padded = PadCondition(slot->cond, PadLength(slot->cond.tokens.size(1)));
    auto row = torch::zeros({1}, torch::kLong);
    slot->cond_rows = {padded.Select(row), padded.Select(row + 1)};
  }

  diffusion::SamplerOptions so;
  so.name = *diffusion::CanonicalSamplerName(r.sampler.empty() ? "ddpm" : r.sampler);
  so.eta = r.eta;
  so.prediction = checkpoint_.config.prediction;
  const int full_steps = r.steps > 0 ? r.steps : diffusion::DefaultSteps(so.name);
  const int t_max = schedule_->num_timesteps();
  if (r.strength < 1) {
    so.start_timestep = std::max(1, static_cast<int>(std::lround(r.strength * t_max)));
    so.steps = std::clamp(static_cast<int>(std::lround(full_steps * r.strength)), 1, so.start_timestep);
  } else {
    so.steps = std::min(full_steps, t_max);
  }
  auto sampler = diffusion::MakeSampler(so, schedule_);
  if (!sampler.ok()) return Invalid(absl::StrFormat("sampler: %s", sampler.status().message()));
  slot->sampler = *std::move(sampler);
  slot->gen = diffusion::MakeGenerator(r.seed, device_);
  slot->scales.text = r.guidance_text >= 0 ? r.guidance_text : checkpoint_.config.guidance_text;
  slot->scales.source = r.guidance_motion >= 0 ? r.guidance_motion : checkpoint_.config.guidance_motion;

  const int64_t t0 = slot->sampler->Timestep(0);
  auto noise = diffusion::Noise({nt, motion::kFeatureDims}, slot->gen).to(device_);
  slot->anchor = checkpoint_.config.source_residual ? torch::zeros_like(slot->source) : slot->source;
  slot->x = r.strength < 1 ? schedule_->QSample(slot->anchor, t0, noise) : noise;
  if (!r.locked_joints.empty() || !r.locked_frames.empty()) {
    slot->lock = torch::zeros({nt, motion::kFeatureDims}, torch::TensorOptions().dtype(torch::kBool).device(device_));
    for (int j : r.locked_joints) MarkJoint(slot->lock, j);
    for (int f : r.locked_frames) slot->lock[f].fill_(true);
    auto held = schedule_->QSample(slot->anchor, t0, diffusion::Noise({nt, motion::kFeatureDims}, slot->gen).to(device_));
    slot->x = torch::where(slot->lock, held, slot->x);
  }
  const int64_t id = slot->id;
  slots_[id] = std::move(slot);
  return id;
}

bool Engine::Cancel(int64_t slot) { return slots_.erase(slot) > 0; }

torch::Tensor Engine::ToTarget(const Slot& s, const torch::Tensor& x) const {
  return checkpoint_.config.source_residual ? x + s.source : x;
}

motion::Features Engine::ToFeatures(const torch::Tensor& normalised, double fps) const {
  auto raw = normalised * std_ + mean_;
  if (first_mean_.defined() && raw.size(0) > 0)
    raw[0].slice(0, 0, data::kTranslationDims) = normalised[0].slice(0, 0, data::kTranslationDims) * first_std_ + first_mean_;
  raw = raw.to(torch::kCPU, torch::kFloat).contiguous();
  motion::Features f;
  f.fps = fps;
  f.num_frames = static_cast<int>(raw.size(0));
  f.data.assign(raw.data_ptr<float>(), raw.data_ptr<float>() + raw.numel());
  return f;
}

std::vector<torch::Tensor> Engine::DenoiseRows(const std::vector<Row>& rows) {
  return workers_ ? DenoiseChunked(rows) : DenoiseBatched(rows);
}

std::vector<torch::Tensor> Engine::DenoiseBatched(const std::vector<Row>& rows) {
  // Rows come as [u rows | m rows | tm rows] (StepSlots).
  const int64_t total = static_cast<int64_t>(rows.size());
  int64_t nu = 0, nt_max = 0;
  for (const Row& r : rows) nu += r.cond_row < 0, nt_max = std::max(nt_max, r.slot->x.size(0));
  auto x = torch::zeros({total, nt_max, motion::kFeatureDims}, torch::TensorOptions().device(device_));
  auto mask = torch::zeros({total, nt_max}, torch::TensorOptions().dtype(torch::kBool).device(device_));
  std::vector<int64_t> t(total), ids;
  for (int64_t r = 0; r < total; ++r) {
    const int64_t len = rows[r].slot->x.size(0);
    x[r].narrow(0, 0, len).copy_(rows[r].slot->x);
    mask[r].narrow(0, 0, len).fill_(true);
    t[r] = rows[r].t;
    ids.push_back(rows[r].slot->id * 4 + rows[r].cond_row + 1);
  }
  if (ids != batch_ids_) {
    // Membership changed: rebuild the batched condition once (a slot's
    // scales, hence its rows, never change).
    auto row0 = torch::zeros({1}, torch::TensorOptions().dtype(torch::kLong).device(device_));
    std::vector<nn::Condition> mt_rows;
    for (int64_t r = nu; r < total; ++r) mt_rows.push_back(rows[r].slot->cond.Select(row0 + rows[r].cond_row));
    batch_u_cond_ = null_.Select(torch::zeros({nu}, torch::TensorOptions().dtype(torch::kLong).device(device_)));
    batch_mt_cond_ = nn::Condition::Cat(mt_rows);
    batch_ids_ = ids;
  }
  auto tt = torch::tensor(t).to(device_);
  auto out_mt = checkpoint_.model->Denoise(x.narrow(0, nu, total - nu), mask.narrow(0, nu, total - nu),
                                           tt.narrow(0, nu, total - nu), batch_mt_cond_);
  auto out = nu == 0 ? out_mt
                     : torch::cat({checkpoint_.model->Denoise(x.narrow(0, 0, nu), mask.narrow(0, 0, nu),
                                                              tt.narrow(0, 0, nu), batch_u_cond_),
                                   out_mt});
  std::vector<torch::Tensor> result;
  for (int64_t r = 0; r < total; ++r) result.push_back(out[r].narrow(0, 0, rows[r].slot->x.size(0)));
  return result;
}

std::vector<torch::Tensor> Engine::DenoiseChunked(const std::vector<Row>& rows) {
  std::vector<PlanRow> plan;
  for (const Row& r : rows)
    plan.push_back({(r.cond_row < 0 ? null_padded_ : r.slot->cond_rows[r.cond_row]).tokens.size(1), r.slot->x.size(0)});
  const std::vector<Chunk> chunks = PlanChunks(plan, checkpoint_.config.heads, options_.chunk_rows);
  std::vector<torch::Tensor> result(rows.size());
  std::vector<std::function<void()>> tasks;
  for (const Chunk& chunk : chunks)
    tasks.push_back([&, chunk] {
      torch::NoGradGuard no_grad;  // thread-local: each worker sets its own
      const int64_t k = static_cast<int64_t>(chunk.rows.size());
      auto x = torch::zeros({k, chunk.target_pad, motion::kFeatureDims});
      auto mask = torch::zeros({k, chunk.target_pad}, torch::TensorOptions().dtype(torch::kBool));
      std::vector<int64_t> t(k);
      std::vector<nn::Condition> conds;
      for (int64_t i = 0; i < k; ++i) {
        const Row& r = rows[chunk.rows[i]];
        const int64_t len = r.slot->x.size(0);
        x[i].narrow(0, 0, len).copy_(r.slot->x);
        mask[i].narrow(0, 0, len).fill_(true);
        t[i] = r.t;
        conds.push_back(r.cond_row < 0 ? null_padded_ : r.slot->cond_rows[r.cond_row]);
      }
      auto out = checkpoint_.model->Denoise(x, mask, torch::tensor(t), k == 1 ? conds[0] : nn::Condition::Cat(conds),
                                            /*rowwise=*/true);
      for (int64_t i = 0; i < k; ++i) result[chunk.rows[i]] = out[i].narrow(0, 0, rows[chunk.rows[i]].slot->x.size(0));
    });
  workers_->Run(tasks);
  return result;
}

std::vector<SlotEvent> Engine::StepSlots() {
  std::vector<SlotEvent> events;
  if (slots_.empty()) return events;
  torch::NoGradGuard no_grad;
  std::vector<Slot*> active;
  for (auto& [id, s] : slots_) active.push_back(s.get());
  const int64_t n = static_cast<int64_t>(active.size());
  // Guidance out = (1 − s_m)·u + (s_m − s_t)·m + s_t·tm: a slot needs its u
  // row only when s_m ≠ 1 and its m row only when s_m ≠ s_t (docs/diffusion.md);
  // with 1:1 it runs the tm row alone, a third of the default's work.
  // Batch layout: rows [0, nu) = u, [nu, nu + nm) = m, then n rows of tm;
  // u_row / m_row: a slot's row in the batch, -1 when skipped.
  std::vector<int64_t> u_row(n, -1), m_row(n, -1);
  const bool all = !options_.skip_unused_branches;
  int64_t nu = 0, nm = 0;
  for (int64_t i = 0; i < n; ++i)
    if (all || active[i]->scales.source != 1.0) u_row[i] = nu++;
  for (int64_t i = 0; i < n; ++i) {
    const auto& sc = active[i]->scales;
    if (all || sc.source != sc.text) m_row[i] = nu + nm++;
  }
  const int64_t rows = nu + nm + n;
  std::vector<Row> plan(rows);
  for (int64_t i = 0; i < n; ++i) {
    Slot* s = active[i];
    const int64_t ts = s->sampler->Timestep(s->sampler->next_step());
    if (u_row[i] >= 0) plan[u_row[i]] = {s, -1, ts};
    if (m_row[i] >= 0) plan[m_row[i]] = {s, 0, ts};
    plan[nu + nm + i] = {s, 1, ts};
  }
  std::vector<torch::Tensor> out;
  try {
    out = DenoiseRows(plan);
    rows_denoised_ += rows;
  } catch (const std::exception& e) {
    // Out of memory or a kernel failure fails this batch's requests, not the process.
    const std::string what = e.what();
    const bool oom = IsOutOfMemoryException(e);
    for (Slot* s : active) {
      SlotEvent ev;
      ev.slot = s->id;
      ev.id = s->request.id;
      ev.error = oom ? OutOfMemoryError(absl::StrFormat("out of memory in a denoiser batch of %d slots (%d rows): %s",
                                                        n, rows, FirstLine(what.c_str())))
                     : absl::InternalError(absl::StrFormat("denoiser failed: %s", what.substr(0, 300)));
      events.push_back(std::move(ev));
      slots_.erase(s->id);
    }
    return events;
  }
  for (int64_t i = 0; i < n; ++i) {
    Slot& s = *active[i];
    const int step = s.sampler->next_step();
    // A skipped branch's weight is 0; standing in tm for m and m for u makes
    // the combination exactly tm-, m- or u-free.
    auto tm = out[nu + nm + i];
    auto m = m_row[i] >= 0 ? out[m_row[i]] : tm;
    auto u = u_row[i] >= 0 ? out[u_row[i]] : m;
    auto guided = diffusion::CombineGuidance(u, m, tm, s.scales.text, s.scales.source);
    SlotEvent ev;
    ev.slot = s.id;
    ev.id = s.request.id;
    auto next = s.sampler->Step(step, s.x, guided, s.gen);
    if (!next.ok()) {
      ev.error = absl::InternalError(absl::StrFormat("sampler step failed: %s", next.status().message()));
      events.push_back(std::move(ev));
      slots_.erase(s.id);
      continue;
    }
    s.x = *next;
    if (s.lock.defined()) {
      const int64_t t_next = s.sampler->NextTimestep(step);
      auto held = t_next > 0 ? schedule_->QSample(s.anchor, t_next, diffusion::Noise(s.x.sizes(), s.gen).to(device_))
                             : s.anchor;
      s.x = torch::where(s.lock, held, s.x);
    }
    ev.step = s.sampler->next_step();
    ev.total_steps = s.sampler->num_steps();
    if (s.request.preview_every > 0 && ev.step % s.request.preview_every == 0 && !s.sampler->done())
      ev.preview = ToFeatures(ToTarget(s, s.sampler->LastX0()), kModelFps);
    if (s.sampler->done()) {
      absl::StatusOr<EditResult> result = Finish(s);
      if (!result.ok()) {
        ev.error = absl::InternalError(absl::StrCat("the edited motion could not be decoded: ",
                                                    result.status().message()));
      } else {
        ev.result = *std::move(result);
      }
      slots_.erase(s.id);
    }
    events.push_back(std::move(ev));
  }
  return events;
}

absl::StatusOr<EditResult> Engine::Finish(Slot& s) {
  EditResult r;
  r.id = s.request.id;
  r.steps = s.sampler->num_steps();
  r.features = ToFeatures(ToTarget(s, s.x), kModelFps);
  r.source_distance = data::ComputeSourceDistance(checkpoint_.stats, s.request.source);
  const bool root_locked = !s.request.locked_frames.empty() ||
                           std::find(s.request.locked_joints.begin(), s.request.locked_joints.end(), 0) !=
                               s.request.locked_joints.end();
  if (options_.anchor_to_floor && !root_locked) {  // a lock keeps the source's own height
    auto floor = motion::FloorHeight(s.request.source);
    if (!floor.ok()) return floor.status();
    if (*floor)
      if (auto shifted = motion::AnchorToFloor(&r.features, **floor); !shifted.ok()) return shifted.status();
  }
  auto m = motion::DecodeFeatures(r.features, s.request.placement);
  if (!m.ok()) return m.status();
  r.motion = *m;
  auto joints = motion::ForwardKinematics(motion::Skeleton::Default(), r.motion);
  if (joints.ok()) r.joints = *joints;
  const auto& tm = s.cond;
  if (tm.joint_change.defined()) {
    auto pred = tm.joint_change[1].to(torch::kCPU, torch::kDouble).contiguous();
    const double* p = pred.data_ptr<double>();
    r.joint_change.assign(motion::kNumBodyJoints, 0.0f);
    for (int c = 0; c < motion::kNumRotationChannels; ++c) {
      double v = p[c];
      if (checkpoint_.target_stats) v = v * checkpoint_.target_stats->std[c] + checkpoint_.target_stats->mean[c];
      r.joint_change[c / 6] += static_cast<float>(v);
    }
  }
  if (tm.similarity_logits.defined()) {
    auto probs = torch::softmax(tm.similarity_logits[1], -1).to(torch::kCPU, torch::kFloat).contiguous();
    // Per frame of the request's source; a retimed source's frame k shows
    // source frame RetimedSourceFrame(k), so source frame i reads the retimed
    // frame nearest to it.
    const int ns = s.request.source.num_frames, seen = static_cast<int>(s.source.size(0));
    auto acc = probs.accessor<float, 2>();
    for (int i = 0; i < ns; ++i) {
      const int k = data::RetimedSourceFrame(i, seen, ns);
      r.frame_similarity.push_back(acc[k][0] + 0.5f * acc[k][1]);
    }
  }
  return r;
}

// LibTorch reports failures (out of memory, a device error, a shape bug) as
// exceptions: none may leave the engine (it would end the process and every
// stream on it). A failed admission fails that request; a failed step fails
// the slots of that batch, and the engine goes on with the next.
absl::StatusOr<int64_t> Engine::Add(const EditRequest& r) {
  try {
    return AddSlot(r);
  } catch (const std::exception& e) {
    if (IsOutOfMemoryException(e))
      return OutOfMemoryError(absl::StrFormat("out of memory admitting the edit: %s", FirstLine(e.what())));
    return absl::InternalError(absl::StrFormat("the engine could not admit the edit: %s", FirstLine(e.what())));
  }
}

std::vector<SlotEvent> Engine::Step() {
  try {
    return StepSlots();
  } catch (const std::exception& e) {
    const absl::Status failed =
        IsOutOfMemoryException(e)
            ? OutOfMemoryError(absl::StrFormat("out of memory in a denoising step of %d slots: %s", slots_.size(),
                                               FirstLine(e.what())))
            : absl::InternalError(absl::StrFormat("the engine failed a denoising step: %s", FirstLine(e.what())));
    std::vector<SlotEvent> events;
    for (auto& [id, slot] : slots_) {
      SlotEvent ev;
      ev.slot = id;
      ev.id = slot->request.id;
      ev.error = failed;
      events.push_back(std::move(ev));
    }
    slots_.clear();
    batch_ids_.clear();
    return events;
  }
}

}  // namespace motionedit::engine
