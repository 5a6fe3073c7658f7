// Reverse-process samplers: DDPM ancestral (the paper's Eq. 2–3), DDIM (η) and
// DPM-Solver++(2M). See docs/diffusion.md for the update equations.
//
// A Sampler holds the state of ONE request's reverse process (its step
// counter, its last x0 estimate, the solver history): one instance per
// request/slot, owned by that slot (std::unique_ptr). It is not thread-safe;
// only the thread that runs the slot calls it. It keeps a shared reference to
// the immutable Schedule. It works on one request's tensors of any shape
// (e.g. [N, 207]) on their device; randomness comes only from the
// at::Generator passed to Step, so a request's result does not depend on what
// else is batched with it.
//
// Protocol, for steps i = 0 .. num_steps()−1 in order:
//   t_i = sampler->Timestep(i)          // model timestep (1..T), descending
//   out = denoiser(x, t_i)              // ε or x0 per SamplerOptions::prediction
//   x   = sampler->Step(i, x, out, gen) // x at Timestep(i+1), or the final x0
// Start: x = Noise(shape, gen) (pure noise, start_timestep = T), or, for an
// SDEdit-style edit of strength τ0/T, x = schedule.QSample(source, τ0, Noise(...))
// with τ0 = options.start_timestep = Timestep(0).
#ifndef MOTIONEDIT_MODEL_DIFFUSION_SAMPLER_H_
#define MOTIONEDIT_MODEL_DIFFUSION_SAMPLER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "model/diffusion/sampler_names.h"
#include "model/diffusion/schedule.h"

namespace motionedit::diffusion {

// Plain value type.
struct SamplerOptions {
  std::string name = "ddpm";  // "ddpm" | "ddim" | "dpmpp2m" (aliases "dpm++2m", "dpmpp_2m")
  // Number of denoiser evaluations, 1..τ0 (τ0 = the start timestep, T for a
  // pure-noise start). 300 with T = 300: the paper's full DDPM chain.
  int steps = kDefaultNumTimesteps;
  double eta = 0.0;  // DDIM only: 0 = deterministic, 1 = DDPM-equivalent variance; must be >= 0
  Prediction prediction = Prediction::kEpsilon;
  // > 0: clamp every x0 estimate to [−clip_x0, clip_x0] (ε is then recomputed
  // from the clamped x0). 0 = off (the default; features are standardised, not
  // bounded).
  double clip_x0 = 0.0;
  // First model timestep τ0 ∈ 1..T; 0 = T (start from pure noise). With
  // τ0 < T the caller starts from x_{τ0} = QSample(source, τ0, ε): an
  // SDEdit-style edit whose strength is τ0/T.
  int start_timestep = 0;
};

// The descending model timesteps of a (respaced) sampler: `steps` values from
// `start` down to ≥ 1, evenly spaced: t_i = round(start·(steps − i)/steps),
// i = 0..steps−1, so t_0 = start; all distinct since steps ≤ start. The
// implicit target after the last step is t = 0 (clean data, ᾱ = 1).
// Errors: start ∉ 1..T, steps ∉ 1..start.
absl::StatusOr<std::vector<int64_t>> SpacedTimesteps(int start, int steps, int num_timesteps);

class Sampler {
 public:
  virtual ~Sampler() = default;
  Sampler(const Sampler&) = delete;
  Sampler& operator=(const Sampler&) = delete;

  const char* name() const { return name_; }
  int num_steps() const { return static_cast<int>(timesteps_.size()); }
  // Model timestep (1..T) for step i ∈ [0, num_steps()), strictly descending.
  int64_t Timestep(int i) const;
  // The timestep step i moves to: Timestep(i+1), or 0 after the last step.
  int64_t NextTimestep(int i) const;
  const std::vector<int64_t>& timesteps() const { return timesteps_; }
  // The step Step expects next (0 at the start, num_steps() when done).
  int next_step() const { return next_step_; }
  bool done() const { return next_step_ >= num_steps(); }
  // The validated options: name canonical ("ddpm", "ddim", "dpmpp2m") and
  // start_timestep resolved (never 0).
  const SamplerOptions& options() const { return options_; }
  const Schedule& schedule() const { return *schedule_; }

  // One reverse step from x_t at Timestep(i), given the (guided) denoiser
  // output for it. Returns x at NextTimestep(i) (after the last step: the
  // final sample). Also records the x0 estimate (LastX0). Keeps no
  // reference to x_t or model_output. The model output is cast to x_t's
  // dtype. Errors: i is not next_step() (FailedPrecondition), shapes differ,
  // x_t not floating point, or gen's device type differs from x_t's
  // (InvalidArgument).
  absl::StatusOr<torch::Tensor> Step(int i, const torch::Tensor& x_t, const torch::Tensor& model_output,
                                     at::Generator& gen);

  // The x0 estimate of the last Step (after clipping): a preview. Undefined
  // tensor before the first Step.
  const torch::Tensor& LastX0() const { return last_x0_; }

 protected:
  Sampler(const char* name, const SamplerOptions& options, std::shared_ptr<const Schedule> schedule,
          std::vector<int64_t> timesteps);

  // x0 and ε are consistent estimates at t = Timestep(i) (whatever the
  // prediction type); returns x at NextTimestep(i).
  virtual torch::Tensor DoStep(int i, const torch::Tensor& x_t, const torch::Tensor& x0, const torch::Tensor& eps,
                               at::Generator& gen) = 0;

  double AlphaBar(int64_t t) const { return schedule_->alpha_bar(t); }

 private:
  const char* name_;
  SamplerOptions options_;
  std::shared_ptr<const Schedule> schedule_;
  std::vector<int64_t> timesteps_;
  int next_step_ = 0;
  torch::Tensor last_x0_;
};

// Validates the options (name, steps, eta, start_timestep, clip_x0) and
// builds the sampler. The sampler keeps `schedule` alive.
absl::StatusOr<std::unique_ptr<Sampler>> MakeSampler(const SamplerOptions& options,
                                                     std::shared_ptr<const Schedule> schedule);

// Standard normal noise of `shape` drawn from gen on gen's device: the one
// path for the initial x_T, the SDEdit noise and the samplers' own noise.
torch::Tensor Noise(at::IntArrayRef shape, at::Generator& gen, torch::ScalarType dtype = torch::kFloat32);

// A fresh generator seeded with `seed` for `device` (CPU: a CPUGeneratorImpl;
// other devices: a clone of the device's default generator, reseeded).
// The generator is not thread-safe: one per request.
at::Generator MakeGenerator(uint64_t seed, torch::Device device = torch::kCPU);

}  // namespace motionedit::diffusion

#endif  // MOTIONEDIT_MODEL_DIFFUSION_SAMPLER_H_
