#include "model/eval/alignment.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

namespace motionedit::eval {

double AlignedJointDistance(const EvalJoints& a, const EvalJoints& b, const JointSet& joints, int band) {
  std::vector<int> js;
  for (int j = 0; j < kNumEvalPoints; ++j)
    if (joints[j]) js.push_back(j);
  const int n = a.num_frames, m = b.num_frames;
  if (js.empty() || n == 0 || m == 0) return -1;
  band = std::max(band, 0);
  auto cost = [&](int i, int k) {
    double s = 0;
    for (int j : js) {
      const double *p = a.At(i, j), *q = b.At(k, j);
      s += std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
    }
    return s / js.size();
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // acc: accumulated cost; len: steps of the chosen path (for the per-step mean).
  std::vector<double> acc(static_cast<size_t>(n) * m, kInf);
  std::vector<int> len(static_cast<size_t>(n) * m, 0);
  auto idx = [m](int i, int k) { return static_cast<size_t>(i) * m + k; };
  for (int i = 0; i < n; ++i) {
    for (int k = std::max(0, i - band); k <= std::min(m - 1, i + band); ++k) {
      double best = i == 0 && k == 0 ? 0 : kInf;
      int best_len = 0;
      auto consider = [&](int pi, int pk) {
        if (pi < 0 || pk < 0 || acc[idx(pi, pk)] == kInf) return;
        if (acc[idx(pi, pk)] < best) best = acc[idx(pi, pk)], best_len = len[idx(pi, pk)];
      };
      consider(i - 1, k - 1);
      consider(i - 1, k);
      consider(i, k - 1);
      if (best == kInf) continue;
      acc[idx(i, k)] = best + cost(i, k);
      len[idx(i, k)] = best_len + 1;
    }
  }
  // Open end: the last frame of either motion, wherever the band reaches it.
  double result = kInf;
  auto end = [&](int i, int k) {
    if (acc[idx(i, k)] < kInf) result = std::min(result, acc[idx(i, k)] / len[idx(i, k)]);
  };
  for (int k = 0; k < m; ++k) end(n - 1, k);
  for (int i = 0; i < n; ++i) end(i, m - 1);
  return result;
}

}  // namespace motionedit::eval
