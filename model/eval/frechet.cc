// FrechetDistance (metrics.h), on LibTorch's symmetric eigendecomposition.
#include <torch/torch.h>

#include "absl/strings/str_format.h"
#include "model/eval/metrics.h"

namespace motionedit::eval {
namespace {

torch::Tensor ToTensor(const Embeddings& e) {
  const int64_t n = static_cast<int64_t>(e.size()), d = static_cast<int64_t>(e[0].size());
  auto t = torch::empty({n, d}, torch::kDouble);
  auto a = t.accessor<double, 2>();
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < d; ++j) a[i][j] = e[i][j];
  return t;
}

// Square root of a symmetric positive semi-definite matrix (negative
// eigenvalues from rounding clamped to zero).
torch::Tensor SqrtPsd(const torch::Tensor& m) {
  auto [values, vectors] = torch::linalg_eigh(m);
  return vectors.matmul(torch::diag(values.clamp_min(0).sqrt())).matmul(vectors.transpose(0, 1));
}

}  // namespace

absl::StatusOr<double> FrechetDistance(const Embeddings& a, const Embeddings& b) {
  if (a.size() < 2 || b.size() < 2) return absl::InvalidArgumentError("Frechet distance needs >= 2 embeddings per set");
  if (a[0].size() != b[0].size()) return absl::InvalidArgumentError("Frechet distance: embeddings of different sizes");
  torch::NoGradGuard no_grad;
  auto x = ToTensor(a), y = ToTensor(b);
  auto mx = x.mean(0), my = y.mean(0);
  auto cx = (x - mx).transpose(0, 1).matmul(x - mx) / (x.size(0) - 1);
  auto cy = (y - my).transpose(0, 1).matmul(y - my) / (y.size(0) - 1);
  auto sx = SqrtPsd(cx);
  auto inner = sx.matmul(cy).matmul(sx);
  inner = (inner + inner.transpose(0, 1)) / 2;
  const double trace_sqrt = torch::linalg_eigvalsh(inner).clamp_min(0).sqrt().sum().item<double>();
  const double mean_term = (mx - my).pow(2).sum().item<double>();
  return mean_term + cx.trace().item<double>() + cy.trace().item<double>() - 2 * trace_sqrt;
}

}  // namespace motionedit::eval
