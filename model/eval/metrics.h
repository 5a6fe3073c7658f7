// The evaluation's statistics (docs/evaluation.md): motion-to-motion
// retrieval (R@1/2/3 and average rank, within shuffled batches or over the
// whole set), ROC-AUC and the Frechet distance between two embedding sets.
// Pure functions; thread-safe.
#ifndef MOTIONEDIT_MODEL_EVAL_METRICS_H_
#define MOTIONEDIT_MODEL_EVAL_METRICS_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"

namespace motionedit::eval {

using Embeddings = std::vector<std::vector<float>>;

struct RetrievalScores {
  double r1 = 0, r2 = 0, r3 = 0;  // share of queries whose own item ranks <= k, in %
  double avg_rank = 0;            // mean 1-based rank of the own item
  int queries = 0;
  int pool = 0;                   // candidates per query (batch size, or the whole set)
};

// Query i's own candidate is candidates[i]. batch_size > 0: the indices are
// shuffled with `seed` and cut into consecutive batches of batch_size (a last
// partial batch is dropped, unless it is the only one), each query ranked
// among its batch; batch_size <= 0: among all candidates. Euclidean distance;
// a tie with the own candidate counts against it (rank = 1 + number of other
// candidates at a distance <= the own one).
absl::StatusOr<RetrievalScores> Retrieval(const Embeddings& queries, const Embeddings& candidates, int batch_size,
                                          uint64_t seed);

// Area under the ROC curve of `scores` separating labels 1 from 0 (ties count
// one half); InvalidArgument when either class is absent.
absl::StatusOr<double> RocAuc(const std::vector<double>& scores, const std::vector<int>& labels);

// Frechet distance between Gaussians fitted to two embedding sets:
// |mu_a - mu_b|^2 + tr(C_a + C_b - 2 (C_a^1/2 C_b C_a^1/2)^1/2), in double
// precision (LibTorch eigendecompositions). Needs >= 2 rows each.
absl::StatusOr<double> FrechetDistance(const Embeddings& a, const Embeddings& b);

}  // namespace motionedit::eval

#endif  // MOTIONEDIT_MODEL_EVAL_METRICS_H_
