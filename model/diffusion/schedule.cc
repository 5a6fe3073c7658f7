#include "model/diffusion/schedule.h"

#include <algorithm>
#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace motionedit::diffusion {
namespace {

constexpr int kMaxNumTimesteps = 100000;
constexpr double kMaxBeta = 0.999;

// f(t) of the cosine schedule, t ∈ [0, T].
double CosineF(double t, double num_timesteps) {
  const double kPi = 3.14159265358979323846;
  const double c = std::cos(((t / num_timesteps + 0.008) / 1.008) * kPi / 2.0);
  return c * c;
}

// A coefficient for every leading-dim sample of x, shaped to broadcast over
// x's trailing dims: per-sample t [B] → [B, 1, ..., 1]; one-element t → scalar.
torch::Tensor Broadcastable(const torch::Tensor& coef, const torch::Tensor& x) {
  if (coef.numel() == 1) return coef.reshape({});
  TORCH_CHECK(coef.dim() == 1 && x.dim() >= 1 && coef.size(0) == x.size(0),
              "timestep tensor must be a scalar or have shape [B] with B = x.size(0); got t ", coef.sizes(),
              " for x ", x.sizes());
  std::vector<int64_t> shape(static_cast<size_t>(x.dim()), 1);
  shape[0] = coef.size(0);
  return coef.reshape(shape);
}

}  // namespace

absl::StatusOr<std::shared_ptr<const Schedule>> Schedule::Create(const ScheduleOptions& options) {
  if (options.kind != "squaredcos_cap_v2") {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown noise schedule '", options.kind, "' (supported: squaredcos_cap_v2)"));
  }
  if (options.num_timesteps < 1 || options.num_timesteps > kMaxNumTimesteps) {
    return absl::InvalidArgumentError(absl::StrCat("number of diffusion timesteps must be in 1..", kMaxNumTimesteps,
                                                   ", got ", options.num_timesteps));
  }
  std::shared_ptr<Schedule> s(new Schedule());
  const int T = options.num_timesteps;
  s->kind_ = options.kind;
  s->num_timesteps_ = T;
  s->betas_.assign(T + 1, 0.0);
  s->alphas_.assign(T + 1, 1.0);
  s->alphas_cumprod_.assign(T + 1, 1.0);
  const double f0 = CosineF(0.0, T);
  for (int t = 1; t <= T; ++t) {
    const double ab_t = CosineF(t, T) / f0;
    const double ab_prev = CosineF(t - 1, T) / f0;
    const double beta = std::min(1.0 - ab_t / ab_prev, kMaxBeta);
    s->betas_[t] = beta;
    s->alphas_[t] = 1.0 - beta;
    s->alphas_cumprod_[t] = s->alphas_cumprod_[t - 1] * (1.0 - beta);
  }
  s->alphas_cumprod_tensor_ =
      torch::tensor(s->alphas_cumprod_, torch::TensorOptions().dtype(torch::kFloat64));
  return std::shared_ptr<const Schedule>(std::move(s));
}

double Schedule::beta(int64_t t) const {
  TORCH_CHECK(t >= 0 && t <= num_timesteps_, "timestep ", t, " out of range 0..", num_timesteps_);
  return betas_[static_cast<size_t>(t)];
}

double Schedule::alpha(int64_t t) const {
  TORCH_CHECK(t >= 0 && t <= num_timesteps_, "timestep ", t, " out of range 0..", num_timesteps_);
  return alphas_[static_cast<size_t>(t)];
}

double Schedule::alpha_bar(int64_t t) const {
  TORCH_CHECK(t >= 0 && t <= num_timesteps_, "timestep ", t, " out of range 0..", num_timesteps_);
  return alphas_cumprod_[static_cast<size_t>(t)];
}

torch::Tensor Schedule::AlphaBar(const torch::Tensor& t) const {
  TORCH_CHECK(!t.is_floating_point(), "timestep tensor must be integral, got ", t.scalar_type());
  const torch::Tensor idx = t.to(torch::kLong);
  if (idx.numel() > 0) {
    const int64_t lo = idx.min().item<int64_t>();
    const int64_t hi = idx.max().item<int64_t>();
    TORCH_CHECK(lo >= 0 && hi <= num_timesteps_, "timesteps must be in 0..", num_timesteps_, ", got range ", lo,
                "..", hi);
  }
  const torch::Tensor table = alphas_cumprod_tensor_.to(t.device());
  return table.index_select(0, idx.reshape({-1})).reshape(idx.sizes());
}

torch::Tensor Schedule::QSample(const torch::Tensor& x0, const torch::Tensor& t, const torch::Tensor& eps) const {
  const torch::Tensor ab = Broadcastable(AlphaBar(t), x0);
  return (ab.sqrt() * x0 + (1.0 - ab).sqrt() * eps).to(x0.scalar_type());
}

torch::Tensor Schedule::QSample(const torch::Tensor& x0, int64_t t, const torch::Tensor& eps) const {
  const double ab = alpha_bar(t);
  return std::sqrt(ab) * x0 + std::sqrt(1.0 - ab) * eps;
}

torch::Tensor Schedule::SampleTimesteps(int64_t batch, at::Generator& gen) const {
  return torch::randint(1, static_cast<int64_t>(num_timesteps_) + 1, {batch}, gen,
                        torch::TensorOptions().dtype(torch::kLong).device(gen.device()));
}

absl::StatusOr<Prediction> ParsePrediction(absl::string_view name) {
  const std::string lower = absl::AsciiStrToLower(name);
  if (lower == "epsilon" || lower == "eps") return Prediction::kEpsilon;
  if (lower == "x0" || lower == "sample") return Prediction::kX0;
  return absl::InvalidArgumentError(
      absl::StrCat("unknown prediction type '", name, "' (expected 'epsilon' or 'x0')"));
}

const char* PredictionName(Prediction prediction) {
  return prediction == Prediction::kEpsilon ? "epsilon" : "x0";
}

torch::Tensor X0FromEpsilon(const Schedule& schedule, const torch::Tensor& x_t, const torch::Tensor& t,
                            const torch::Tensor& eps) {
  const torch::Tensor ab = Broadcastable(schedule.AlphaBar(t), x_t);
  return ((x_t - (1.0 - ab).sqrt() * eps) / ab.sqrt()).to(x_t.scalar_type());
}

torch::Tensor EpsilonFromX0(const Schedule& schedule, const torch::Tensor& x_t, const torch::Tensor& t,
                            const torch::Tensor& x0) {
  const torch::Tensor ab = Broadcastable(schedule.AlphaBar(t), x_t);
  return ((x_t - ab.sqrt() * x0) / (1.0 - ab).sqrt()).to(x_t.scalar_type());
}

torch::Tensor X0FromEpsilon(const Schedule& schedule, const torch::Tensor& x_t, int64_t t, const torch::Tensor& eps) {
  TORCH_CHECK(t >= 1, "X0FromEpsilon needs t >= 1, got ", t);
  const double ab = schedule.alpha_bar(t);
  return (x_t - std::sqrt(1.0 - ab) * eps) / std::sqrt(ab);
}

torch::Tensor EpsilonFromX0(const Schedule& schedule, const torch::Tensor& x_t, int64_t t, const torch::Tensor& x0) {
  TORCH_CHECK(t >= 1, "EpsilonFromX0 needs t >= 1, got ", t);
  const double ab = schedule.alpha_bar(t);
  return (x_t - std::sqrt(ab) * x0) / std::sqrt(1.0 - ab);
}

torch::Tensor TrainingTarget(Prediction prediction, const torch::Tensor& x0, const torch::Tensor& eps) {
  return prediction == Prediction::kEpsilon ? eps : x0;
}

}  // namespace motionedit::diffusion
