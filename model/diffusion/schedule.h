// The diffusion noise schedule, the forward (noising) process and the
// conversions between the model's prediction types.
//
// Timestep convention (used by everything in model/diffusion): timesteps are
// 1-based, as in the paper (§3.1, Eq. 1): t ∈ {1, ..., T}. alpha_bar(0) = 1 is
// the clean data; alpha_bar(t) = ∏_{s=1..t} (1 − β_s). The denoiser is given
// exactly this integer t (1..T) for a sample x_t; it never sees t = 0. Training
// draws t uniformly from {1..T} (SampleTimesteps).
//
// Schedule `squaredcos_cap_v2` (cosine, Nichol & Dhariwal):
//   f(t) = cos²(((t/T + 0.008) / 1.008) · π/2),  ᾱ(t) = f(t)/f(0),
//   β_t = min(1 − ᾱ(t)/ᾱ(t−1), 0.999),  t = 1..T,
// and the stored alpha_bar is the cumulative product of (1 − β_t), so that it
// is consistent with the (capped) betas: it equals f(t)/f(0) except at t = T,
// where the cap makes ᾱ_T small but non-zero (≈ 2.7e-8 for T = 300).
//
// Schedule is immutable after construction: thread-safe, shared between
// requests through std::shared_ptr<const Schedule>. The free functions are
// pure and thread-safe; returned tensors are owned by the caller.
#ifndef MOTIONEDIT_MODEL_DIFFUSION_SCHEDULE_H_
#define MOTIONEDIT_MODEL_DIFFUSION_SCHEDULE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace motionedit::diffusion {

inline constexpr int kDefaultNumTimesteps = 300;

struct ScheduleOptions {
  std::string kind = "squaredcos_cap_v2";  // the only kind implemented
  int num_timesteps = kDefaultNumTimesteps;  // T, 1..100000
};

class Schedule {
 public:
  // Errors: unknown kind, T out of range.
  static absl::StatusOr<std::shared_ptr<const Schedule>> Create(const ScheduleOptions& options);

  int num_timesteps() const { return num_timesteps_; }
  const std::string& kind() const { return kind_; }

  // t ∈ 1..T (t = 0 returns 0 for beta, 1 for alpha). Out of range: aborts
  // with a torch error (programming error).
  double beta(int64_t t) const;
  double alpha(int64_t t) const;
  // t ∈ 0..T; alpha_bar(0) = 1.
  double alpha_bar(int64_t t) const;

  // Index t = 0..T (index 0: beta 0, alpha 1, alpha_bar 1).
  const std::vector<double>& betas() const { return betas_; }
  const std::vector<double>& alphas() const { return alphas_; }
  const std::vector<double>& alphas_cumprod() const { return alphas_cumprod_; }

  // ᾱ_t gathered for a per-sample timestep tensor t (int64, any shape, values
  // 0..T), as float64 on t's device, same shape as t.
  torch::Tensor AlphaBar(const torch::Tensor& t) const;

  // Forward noising: x_t = √ᾱ_t x0 + √(1−ᾱ_t) ε. t is an int64 tensor of
  // shape [B] (x0.size(0) == B, one timestep per sample, broadcast over the
  // trailing dims) or a scalar/one-element tensor (the same t for all). The
  // result has x0's dtype and device.
  torch::Tensor QSample(const torch::Tensor& x0, const torch::Tensor& t, const torch::Tensor& eps) const;
  torch::Tensor QSample(const torch::Tensor& x0, int64_t t, const torch::Tensor& eps) const;

  // Uniform training timesteps in {1..T}: int64 tensor [batch] on gen's device.
  torch::Tensor SampleTimesteps(int64_t batch, at::Generator& gen) const;

 private:
  Schedule() = default;

  std::string kind_;
  int num_timesteps_ = 0;
  std::vector<double> betas_, alphas_, alphas_cumprod_;
  torch::Tensor alphas_cumprod_tensor_;  // float64 CPU [T+1]
};

// What the denoiser predicts.
enum class Prediction {
  kEpsilon,  // the noise ε (the paper, Eq. 1)
  kX0,       // the clean sample x0 (the reference code)
};

// "epsilon" (alias "eps") or "x0" (alias "sample"); anything else is an error.
absl::StatusOr<Prediction> ParsePrediction(absl::string_view name);
const char* PredictionName(Prediction prediction);

// Conversions given x_t and t (1..T). The tensor-t overloads take an int64
// tensor [B] (one timestep per leading-dim sample) or a one-element tensor.
// Results have x_t's dtype and device.
torch::Tensor X0FromEpsilon(const Schedule& schedule, const torch::Tensor& x_t, const torch::Tensor& t,
                            const torch::Tensor& eps);
torch::Tensor EpsilonFromX0(const Schedule& schedule, const torch::Tensor& x_t, const torch::Tensor& t,
                            const torch::Tensor& x0);
torch::Tensor X0FromEpsilon(const Schedule& schedule, const torch::Tensor& x_t, int64_t t, const torch::Tensor& eps);
torch::Tensor EpsilonFromX0(const Schedule& schedule, const torch::Tensor& x_t, int64_t t, const torch::Tensor& x0);

// The training regression target for the prediction type: ε or x0.
torch::Tensor TrainingTarget(Prediction prediction, const torch::Tensor& x0, const torch::Tensor& eps);

}  // namespace motionedit::diffusion

#endif  // MOTIONEDIT_MODEL_DIFFUSION_SCHEDULE_H_
