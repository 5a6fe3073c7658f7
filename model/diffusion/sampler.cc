// The Sampler base class (step protocol, prediction-type conversion), timestep
// respacing, noise and generators. The three samplers and the factory are in
// samplers.cc.
#include "model/diffusion/sampler.h"

#include <cmath>
#include <mutex>
#include <utility>

#include <ATen/CPUGeneratorImpl.h>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace motionedit::diffusion {

absl::StatusOr<std::vector<int64_t>> SpacedTimesteps(int start, int steps, int num_timesteps) {
  if (start < 1 || start > num_timesteps) {
    return absl::InvalidArgumentError(
        absl::StrCat("start timestep must be in 1..", num_timesteps, " (0 = T), got ", start));
  }
  if (steps < 1 || steps > start) {
    return absl::InvalidArgumentError(absl::StrCat("number of sampling steps must be in 1..", start,
                                                   start < num_timesteps ? " (the start timestep)" : " (T)",
                                                   ", got ", steps));
  }
  std::vector<int64_t> t(static_cast<size_t>(steps));
  for (int i = 0; i < steps; ++i) {
    // Exact integer rounding of start·(steps−i)/steps (half up).
    const int64_t num = static_cast<int64_t>(start) * (steps - i);
    t[static_cast<size_t>(i)] = (2 * num + steps) / (2 * static_cast<int64_t>(steps));
  }
  return t;
}

Sampler::Sampler(const char* name, const SamplerOptions& options, std::shared_ptr<const Schedule> schedule,
                 std::vector<int64_t> timesteps)
    : name_(name), options_(options), schedule_(std::move(schedule)), timesteps_(std::move(timesteps)) {}

int64_t Sampler::Timestep(int i) const {
  TORCH_CHECK(i >= 0 && i < num_steps(), "sampler step ", i, " out of range 0..", num_steps() - 1);
  return timesteps_[static_cast<size_t>(i)];
}

int64_t Sampler::NextTimestep(int i) const {
  TORCH_CHECK(i >= 0 && i < num_steps(), "sampler step ", i, " out of range 0..", num_steps() - 1);
  return i + 1 < num_steps() ? timesteps_[static_cast<size_t>(i + 1)] : 0;
}

absl::StatusOr<torch::Tensor> Sampler::Step(int i, const torch::Tensor& x_t, const torch::Tensor& model_output,
                                            at::Generator& gen) {
  if (done()) {
    return absl::FailedPreconditionError(
        absl::StrCat(name_, " sampler: all ", num_steps(), " steps are done (step ", i, " requested)"));
  }
  if (i != next_step_) {
    return absl::FailedPreconditionError(
        absl::StrCat(name_, " sampler: steps must run in order; expected step ", next_step_, ", got ", i));
  }
  if (!x_t.defined() || !model_output.defined()) {
    return absl::InvalidArgumentError(absl::StrCat(name_, " sampler: undefined x_t or model output tensor"));
  }
  if (x_t.sizes() != model_output.sizes()) {
    return absl::InvalidArgumentError(absl::StrCat(name_, " sampler: model output shape ",
                                                   c10::str(model_output.sizes()), " differs from x_t shape ",
                                                   c10::str(x_t.sizes())));
  }
  if (!x_t.is_floating_point()) {
    return absl::InvalidArgumentError(absl::StrCat(name_, " sampler: x_t must be floating point"));
  }
  if (!gen.defined() || gen.device().type() != x_t.device().type()) {
    return absl::InvalidArgumentError(absl::StrCat(name_, " sampler: the generator's device (",
                                                   gen.defined() ? c10::str(gen.device()) : std::string("none"),
                                                   ") differs from the tensors' device (", c10::str(x_t.device()),
                                                   ")"));
  }
  const int64_t t = timesteps_[static_cast<size_t>(i)];
  const torch::Tensor out = model_output.to(x_t.scalar_type());
  torch::Tensor x0, eps;
  if (options_.prediction == Prediction::kEpsilon) {
    eps = out;
    x0 = X0FromEpsilon(*schedule_, x_t, t, eps);
  } else {
    // Own the estimate: the caller may reuse its output buffer, and the
    // sampler keeps x0 (LastX0, the DPM-Solver++ history).
    x0 = out.is_same(model_output) ? out.clone() : out;
  }
  if (options_.clip_x0 > 0.0) {
    x0 = x0.clamp(-options_.clip_x0, options_.clip_x0);
    eps = torch::Tensor();  // recomputed from the clamped x0
  }
  if (!eps.defined()) eps = EpsilonFromX0(*schedule_, x_t, t, x0);
  torch::Tensor next = DoStep(i, x_t, x0, eps, gen);
  last_x0_ = x0;
  ++next_step_;
  return next;
}

torch::Tensor Noise(at::IntArrayRef shape, at::Generator& gen, torch::ScalarType dtype) {
  return torch::randn(shape, gen, torch::TensorOptions().dtype(dtype).device(gen.device()));
}

at::Generator MakeGenerator(uint64_t seed, torch::Device device) {
  if (device.is_cpu()) return at::make_generator<at::CPUGeneratorImpl>(seed);
  const at::Generator& def = at::globalContext().defaultGenerator(device);
  at::Generator gen;
  {
    std::lock_guard<std::mutex> lock(const_cast<at::Generator&>(def).mutex());
    gen = def.clone();
  }
  gen.set_current_seed(seed);
  return gen;
}

}  // namespace motionedit::diffusion
