// Two-scale classifier-free guidance (DESIGN.md "Diffusion and sampling"):
// three denoiser branches per step,
//   u  = g(x_t; no text, no source),
//   m  = g(x_t; no text, source),
//   tm = g(x_t; text, source),
// combined as  out = u + s_m·(m − u) + s_t·(tm − m)  (s_t = text scale,
// s_m = source scale, both 2.0 by default). The weights sum to one, so the
// combination is the same whether the denoiser predicts ε or x0.
//
// Batch layout of the ONE batched forward over B requests (slots) × 3
// branches: block-major, rows [0, B) = u, [B, 2B) = m, [2B, 3B) = tm, and row
// b of each block belongs to slot b. StackBranches builds inputs in this
// layout (conditions, x_t, timesteps, masks: anything with a leading batch
// dim), SplitBranches / CombineBatchedGuidance read the output back.
//
// All functions are pure and thread-safe; results are owned by the caller.
#ifndef MOTIONEDIT_MODEL_DIFFUSION_GUIDANCE_H_
#define MOTIONEDIT_MODEL_DIFFUSION_GUIDANCE_H_

#include <torch/torch.h>

#include "absl/status/statusor.h"
#include "absl/types/span.h"

namespace motionedit::diffusion {

inline constexpr double kDefaultTextScale = 2.0;
inline constexpr double kDefaultSourceScale = 2.0;

// Plain value type.
struct GuidanceScales {
  double text = kDefaultTextScale;    // s_t
  double source = kDefaultSourceScale;  // s_m
};

// u + s_m·(m − u) + s_t·(tm − m). Same shapes (or broadcastable).
torch::Tensor CombineGuidance(const torch::Tensor& u, const torch::Tensor& m, const torch::Tensor& tm,
                              double s_t = kDefaultTextScale, double s_m = kDefaultSourceScale);

// The three branches of one batched output, views into it.
struct GuidanceBranches {
  torch::Tensor u, m, tm;  // each [B, ...]
};

// [B, ...] × 3 → [3B, ...] in the layout above. Error when the shapes differ.
absl::StatusOr<torch::Tensor> StackBranches(const torch::Tensor& u, const torch::Tensor& m, const torch::Tensor& tm);
// The same tensor for all three branches (x_t, timesteps, target masks):
// x [B, ...] → [3B, ...].
torch::Tensor RepeatForBranches(const torch::Tensor& x);

// [3B, ...] → its three blocks. Error when size(0) is not a multiple of 3.
absl::StatusOr<GuidanceBranches> SplitBranches(const torch::Tensor& batched);

// [3B, ...] → guided [B, ...]. `scales` has one entry per slot (B) or a
// single entry for all; errors otherwise.
absl::StatusOr<torch::Tensor> CombineBatchedGuidance(const torch::Tensor& batched,
                                                     absl::Span<const GuidanceScales> scales);

}  // namespace motionedit::diffusion

#endif  // MOTIONEDIT_MODEL_DIFFUSION_GUIDANCE_H_
