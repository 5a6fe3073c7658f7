// DDPM ancestral, DDIM and DPM-Solver++(2M), and the MakeSampler factory.
// Notation: t = Timestep(i), p = NextTimestep(i) (0 after the last step),
// ᾱ_t, ᾱ_p from the schedule (ᾱ_0 = 1). The update equations are written out
// in docs/diffusion.md.
#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "model/diffusion/sampler.h"

namespace motionedit::diffusion {
namespace {

// DDPM ancestral sampling on the (respaced) chain t → p with
// β' = 1 − ᾱ_t/ᾱ_p (= β_t when p = t − 1) and β̃ = (1−ᾱ_p)/(1−ᾱ_t)·β'.
// ε-prediction (no clipping): the paper's Eq. 3,
//   x_p = (x_t − β'/√(1−ᾱ_t)·ε̂)/√(1−β') + √β̃·z;
// otherwise the same posterior mean written with x̂0,
//   x_p = √ᾱ_p β'/(1−ᾱ_t)·x̂0 + √(1−β')(1−ᾱ_p)/(1−ᾱ_t)·x_t + √β̃·z.
// No noise on the last step (β̃ = 0 there since ᾱ_0 = 1).
class DdpmSampler final : public Sampler {
 public:
  DdpmSampler(const SamplerOptions& o, std::shared_ptr<const Schedule> s, std::vector<int64_t> t)
      : Sampler("ddpm", o, std::move(s), std::move(t)) {}

 protected:
  torch::Tensor DoStep(int i, const torch::Tensor& x_t, const torch::Tensor& x0, const torch::Tensor& eps,
                       at::Generator& gen) override {
    const int64_t t = Timestep(i), p = NextTimestep(i);
    const double ab_t = AlphaBar(t), ab_p = AlphaBar(p);
    const double beta = (p == t - 1) ? schedule().beta(t) : 1.0 - ab_t / ab_p;
    const double alpha = 1.0 - beta;
    const double var = (1.0 - ab_p) / (1.0 - ab_t) * beta;
    torch::Tensor mean;
    if (options().prediction == Prediction::kEpsilon && options().clip_x0 <= 0.0) {
      mean = (x_t - (beta / std::sqrt(1.0 - ab_t)) * eps) / std::sqrt(alpha);
    } else {
      mean = (std::sqrt(ab_p) * beta / (1.0 - ab_t)) * x0 + (std::sqrt(alpha) * (1.0 - ab_p) / (1.0 - ab_t)) * x_t;
    }
    if (var <= 0.0) return mean;
    return mean + std::sqrt(var) * Noise(x_t.sizes(), gen, x_t.scalar_type()).to(x_t.device());
  }
};

// DDIM (Song et al.): x_p = √ᾱ_p·x̂0 + √(1−ᾱ_p−σ²)·ε̂ + σ·z with
// σ = η·√((1−ᾱ_p)/(1−ᾱ_t))·√(1−ᾱ_t/ᾱ_p). η = 0: deterministic; η = 1: the
// DDPM posterior variance β̃ (same chain as DdpmSampler).
class DdimSampler final : public Sampler {
 public:
  DdimSampler(const SamplerOptions& o, std::shared_ptr<const Schedule> s, std::vector<int64_t> t)
      : Sampler("ddim", o, std::move(s), std::move(t)) {}

 protected:
  torch::Tensor DoStep(int i, const torch::Tensor& x_t, const torch::Tensor& x0, const torch::Tensor& eps,
                       at::Generator& gen) override {
    const int64_t t = Timestep(i), p = NextTimestep(i);
    const double ab_t = AlphaBar(t), ab_p = AlphaBar(p);
    const double sigma =
        options().eta * std::sqrt((1.0 - ab_p) / (1.0 - ab_t)) * std::sqrt(std::max(0.0, 1.0 - ab_t / ab_p));
    const double dir = std::sqrt(std::max(0.0, 1.0 - ab_p - sigma * sigma));
    torch::Tensor next = std::sqrt(ab_p) * x0 + dir * eps;
    if (sigma <= 0.0) return next;
    return next + sigma * Noise(x_t.sizes(), gen, x_t.scalar_type()).to(x_t.device());
  }
};

// DPM-Solver++(2M) (Lu et al. 2022), data prediction, multistep. With
// α = √ᾱ, σ = √(1−ᾱ), λ = log(α/σ), h = λ_p − λ_t:
//   x_p = (σ_p/σ_t)·x_t − α_p·(e^{−h} − 1)·D,
// D = x̂0_t on the first step (first order), otherwise
//   D = (1 + 1/(2r))·x̂0_t − 1/(2r)·x̂0_prev,  r = h_prev/h,
// h_prev = λ_t − λ_prev. The last step (to p = 0, σ_p = 0, λ_p = ∞) is first
// order, which gives x_0 = x̂0_t.
class DpmSolverPP2MSampler final : public Sampler {
 public:
  DpmSolverPP2MSampler(const SamplerOptions& o, std::shared_ptr<const Schedule> s, std::vector<int64_t> t)
      : Sampler("dpmpp2m", o, std::move(s), std::move(t)) {}

 protected:
  torch::Tensor DoStep(int i, const torch::Tensor& x_t, const torch::Tensor& x0, const torch::Tensor& eps,
                       at::Generator& gen) override {
    const int64_t t = Timestep(i), p = NextTimestep(i);
    const double lambda_t = Lambda(t);
    torch::Tensor next;
    if (p == 0) {
      next = x0;
    } else {
      const double ab_t = AlphaBar(t), ab_p = AlphaBar(p);
      const double sigma_t = std::sqrt(1.0 - ab_t), sigma_p = std::sqrt(1.0 - ab_p);
      const double alpha_p = std::sqrt(ab_p);
      const double h = Lambda(p) - lambda_t;
      torch::Tensor d = x0;
      if (prev_x0_.defined()) {
        const double r = (lambda_t - prev_lambda_) / h;
        d = (1.0 + 0.5 / r) * x0 - (0.5 / r) * prev_x0_;
      }
      next = (sigma_p / sigma_t) * x_t - (alpha_p * std::expm1(-h)) * d;
    }
    prev_x0_ = x0;
    prev_lambda_ = lambda_t;
    return next;
  }

 private:
  double Lambda(int64_t t) const {
    const double ab = AlphaBar(t);
    return 0.5 * (std::log(ab) - std::log1p(-ab));
  }

  torch::Tensor prev_x0_;
  double prev_lambda_ = 0.0;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Sampler>> MakeSampler(const SamplerOptions& options,
                                                     std::shared_ptr<const Schedule> schedule) {
  if (schedule == nullptr) return absl::InvalidArgumentError("MakeSampler: no noise schedule");
  absl::StatusOr<std::string> name = CanonicalSamplerName(options.name);
  if (!name.ok()) return name.status();
  if (!(options.eta >= 0.0) || !std::isfinite(options.eta)) {
    return absl::InvalidArgumentError(absl::StrCat("DDIM eta must be a finite value >= 0, got ", options.eta));
  }
  if (!(options.clip_x0 >= 0.0)) {
    return absl::InvalidArgumentError(absl::StrCat("clip_x0 must be >= 0 (0 = off), got ", options.clip_x0));
  }
  const int T = schedule->num_timesteps();
  if (options.start_timestep < 0 || options.start_timestep > T) {
    return absl::InvalidArgumentError(
        absl::StrCat("start timestep must be in 1..", T, " (0 = T, pure noise), got ", options.start_timestep));
  }
  const int start = options.start_timestep == 0 ? T : options.start_timestep;
  absl::StatusOr<std::vector<int64_t>> timesteps = SpacedTimesteps(start, options.steps, T);
  if (!timesteps.ok()) return timesteps.status();
  SamplerOptions canonical = options;
  canonical.name = *name;
  canonical.start_timestep = start;
  std::unique_ptr<Sampler> sampler;
  if (*name == "ddpm") {
    sampler = std::make_unique<DdpmSampler>(canonical, std::move(schedule), std::move(*timesteps));
  } else if (*name == "ddim") {
    sampler = std::make_unique<DdimSampler>(canonical, std::move(schedule), std::move(*timesteps));
  } else {
    sampler = std::make_unique<DpmSolverPP2MSampler>(canonical, std::move(schedule), std::move(*timesteps));
  }
  return sampler;
}

}  // namespace motionedit::diffusion
