// The textbook scalar soft-DTW recursion (benchmark baseline, test oracle).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "model/softdtw/softdtw.h"

namespace motionedit::softdtw {

std::vector<double> SoftDtwScalarReference(const double* x, int n,
                                           const double* y, int m, int channels,
                                           double gamma) {
  if (x == nullptr || y == nullptr || n <= 0 || m <= 0 || channels <= 0 ||
      !(gamma > 0.0)) {
    return {};
  }
  const double inf = std::numeric_limits<double>::infinity();
  const size_t cols = static_cast<size_t>(m) + 1;
  std::vector<double> r((static_cast<size_t>(n) + 1) * cols);
  std::vector<double> result(channels);
  for (int c = 0; c < channels; ++c) {
    std::fill(r.begin(), r.end(), inf);
    r[0] = 0.0;
    for (int i = 1; i <= n; ++i) {
      const double xi = x[static_cast<size_t>(i - 1) * channels + c];
      for (int j = 1; j <= m; ++j) {
        const double yj = y[static_cast<size_t>(j - 1) * channels + c];
        const double a = r[(i - 1) * cols + (j - 1)];
        const double b = r[(i - 1) * cols + j];
        const double l = r[i * cols + (j - 1)];
        const double lo = std::min({a, b, l});
        const double sum = std::exp(-(a - lo) / gamma) +
                           std::exp(-(b - lo) / gamma) +
                           std::exp(-(l - lo) / gamma);
        const double d = (xi - yj) * (xi - yj);
        r[i * cols + j] = d + lo - gamma * std::log(sum);
      }
    }
    result[c] = r[static_cast<size_t>(n) * cols + m];
  }
  return result;
}

}  // namespace motionedit::softdtw
