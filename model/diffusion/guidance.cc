#include "model/diffusion/guidance.h"

#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace motionedit::diffusion {

torch::Tensor CombineGuidance(const torch::Tensor& u, const torch::Tensor& m, const torch::Tensor& tm, double s_t,
                              double s_m) {
  return u + s_m * (m - u) + s_t * (tm - m);
}

absl::StatusOr<torch::Tensor> StackBranches(const torch::Tensor& u, const torch::Tensor& m,
                                            const torch::Tensor& tm) {
  if (!u.defined() || !m.defined() || !tm.defined()) {
    return absl::InvalidArgumentError("StackBranches: undefined branch tensor");
  }
  if (u.dim() == 0 || u.sizes() != m.sizes() || u.sizes() != tm.sizes()) {
    return absl::InvalidArgumentError(absl::StrCat("StackBranches: branch shapes must be equal with a batch dim; got u ",
                                                   c10::str(u.sizes()), ", m ", c10::str(m.sizes()), ", tm ",
                                                   c10::str(tm.sizes())));
  }
  return torch::cat({u, m, tm}, 0);
}

torch::Tensor RepeatForBranches(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() >= 1, "RepeatForBranches needs a batch dim");
  std::vector<int64_t> reps(static_cast<size_t>(x.dim()), 1);
  reps[0] = 3;
  return x.repeat(reps);
}

absl::StatusOr<GuidanceBranches> SplitBranches(const torch::Tensor& batched) {
  if (!batched.defined() || batched.dim() == 0 || batched.size(0) % 3 != 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "SplitBranches: batched output must have 3·B rows (u, m, tm blocks); got shape ",
        batched.defined() ? c10::str(batched.sizes()) : std::string("undefined")));
  }
  const int64_t b = batched.size(0) / 3;
  return GuidanceBranches{batched.narrow(0, 0, b), batched.narrow(0, b, b), batched.narrow(0, 2 * b, b)};
}

absl::StatusOr<torch::Tensor> CombineBatchedGuidance(const torch::Tensor& batched,
                                                     absl::Span<const GuidanceScales> scales) {
  absl::StatusOr<GuidanceBranches> br = SplitBranches(batched);
  if (!br.ok()) return br.status();
  const int64_t b = br->u.size(0);
  if (scales.size() == 1) return CombineGuidance(br->u, br->m, br->tm, scales[0].text, scales[0].source);
  if (static_cast<int64_t>(scales.size()) != b) {
    return absl::InvalidArgumentError(absl::StrCat("CombineBatchedGuidance: ", scales.size(),
                                                   " guidance scales for ", b, " slots (need 1 or ", b, ")"));
  }
  std::vector<double> st, sm;
  for (const GuidanceScales& s : scales) {
    st.push_back(s.text);
    sm.push_back(s.source);
  }
  std::vector<int64_t> shape(static_cast<size_t>(batched.dim()), 1);
  shape[0] = b;
  const auto opts = torch::TensorOptions().dtype(torch::kFloat64);
  const torch::Tensor t = torch::tensor(st, opts).reshape(shape).to(batched.device(), batched.scalar_type());
  const torch::Tensor m = torch::tensor(sm, opts).reshape(shape).to(batched.device(), batched.scalar_type());
  return br->u + m * (br->m - br->u) + t * (br->tm - br->m);
}

}  // namespace motionedit::diffusion
