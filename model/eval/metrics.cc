#include "model/eval/metrics.h"

#include <algorithm>
#include <numeric>

#include "absl/strings/str_format.h"
#include "model/data/rng.h"

namespace motionedit::eval {
namespace {

double Distance2(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (static_cast<double>(a[i]) - b[i]) * (static_cast<double>(a[i]) - b[i]);
  return s;
}

}  // namespace

absl::StatusOr<RetrievalScores> Retrieval(const Embeddings& queries, const Embeddings& candidates, int batch_size,
                                          uint64_t seed) {
  const int n = static_cast<int>(queries.size());
  if (n == 0 || candidates.size() != queries.size())
    return absl::InvalidArgumentError(absl::StrFormat("retrieval needs as many candidates as queries (%d vs %d, > 0)",
                                                      n, candidates.size()));
  for (int i = 0; i < n; ++i)
    if (queries[i].size() != candidates[0].size() || candidates[i].size() != candidates[0].size())
      return absl::InvalidArgumentError("retrieval: embeddings of different sizes");
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::vector<std::vector<int>> groups;
  if (batch_size > 0 && batch_size < n) {
    data::Rng rng(seed);
    for (int i = n - 1; i > 0; --i) std::swap(order[i], order[rng.Int(i + 1)]);
    for (int start = 0; start + batch_size <= n; start += batch_size)
      groups.emplace_back(order.begin() + start, order.begin() + start + batch_size);
  } else {
    groups.push_back(order);
  }
  RetrievalScores s;
  s.pool = static_cast<int>(groups[0].size());
  for (const auto& g : groups) {
    for (int q : g) {
      const double own = Distance2(queries[q], candidates[q]);
      int rank = 1;
      for (int c : g)
        if (c != q && Distance2(queries[q], candidates[c]) <= own) ++rank;
      s.r1 += rank <= 1, s.r2 += rank <= 2, s.r3 += rank <= 3;
      s.avg_rank += rank;
      ++s.queries;
    }
  }
  s.r1 *= 100.0 / s.queries, s.r2 *= 100.0 / s.queries, s.r3 *= 100.0 / s.queries;
  s.avg_rank /= s.queries;
  return s;
}

absl::StatusOr<double> RocAuc(const std::vector<double>& scores, const std::vector<int>& labels) {
  if (scores.size() != labels.size()) return absl::InvalidArgumentError("ROC-AUC: scores and labels differ in size");
  std::vector<int> idx(scores.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return scores[a] < scores[b]; });
  // Mann-Whitney U with mid-ranks for ties.
  double rank_sum = 0;
  int64_t pos = 0, neg = 0;
  for (size_t i = 0; i < idx.size();) {
    size_t j = i;
    while (j < idx.size() && scores[idx[j]] == scores[idx[i]]) ++j;
    const double mid = (i + 1 + j) / 2.0;
    for (size_t k = i; k < j; ++k)
      if (labels[idx[k]]) rank_sum += mid, ++pos;
      else ++neg;
    i = j;
  }
  if (pos == 0 || neg == 0) return absl::InvalidArgumentError("ROC-AUC needs both positive and negative labels");
  return (rank_sum - pos * (pos + 1) / 2.0) / (static_cast<double>(pos) * neg);
}

}  // namespace motionedit::eval
