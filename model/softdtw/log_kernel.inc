// Internal: the log-domain soft-DTW kernel (the fallback for extreme
// cost / gamma ratios; see scaled_kernel.inc for the fast one). Part of
// kernel_variant.inc, compiled once per ISA variant.
//
// Two rolling rows of (m + 1) cells; a cell holds `stride` channel values, so
// the innermost loop runs over channel vectors. Each cell costs two exp and
// one log per channel: with lo <= mid <= hi the three predecessors,
//   softmin(a,b,c) = lo - g log(1 + exp((lo - mid)/g) + exp((lo - hi)/g)).

namespace {

// Cells of U * LANES consecutive channels of one (i, j).
template <int U>
inline void LogDomainCells(const double* diag, const double* up,
                           const double* left, const double* xi,
                           const double* yj, double* out, VecD gamma,
                           VecD inv_gamma) {
  constexpr int L = MOTIONEDIT_SDTW_LANES;
  VecD lo[U], e_mid[U], e_hi[U];
  MOTIONEDIT_SDTW_EACH {
    const VecD a = Load(diag + u * L);
    const VecD b = Load(up + u * L);
    const VecD l = Load(left + u * L);
    const VecD lo_ab = Min(a, b);
    const VecD hi_ab = Max(a, b);
    lo[u] = Min(lo_ab, l);
    const VecD mid = Max(lo_ab, Min(hi_ab, l));
    const VecD hi = Max(hi_ab, l);
    // At least one predecessor is finite for i, j >= 1, so `lo` is finite;
    // infinite mid/hi give -inf arguments, i.e. exp = 0.
    e_mid[u] = (lo[u] - mid) * inv_gamma;
    e_hi[u] = (lo[u] - hi) * inv_gamma;
  }
  ExpNonPositive(e_mid);
  ExpNonPositive(e_hi);
  VecD s[U];
  MOTIONEDIT_SDTW_EACH { s[u] = Splat(1.0) + e_mid[u] + e_hi[u]; }
  LogOneToFour(s);
  MOTIONEDIT_SDTW_EACH {
    const VecD diff = Load(xi + u * L) - Load(yj + u * L);
    Store(out + u * L, diff * diff + (lo[u] - gamma * s[u]));
  }
}

}  // namespace

void LogDomainKernel(const KernelArgs& args) {
  constexpr long L = MOTIONEDIT_SDTW_LANES;
  constexpr long kGroup = kLogDomainUnroll * L;  // channels per unrolled step
  const int n = args.n;
  const int m = args.m;
  const long stride = args.stride;
  const long grouped = stride / kGroup * kGroup;
  const VecD gamma = Splat(args.gamma);
  const VecD inv_gamma = Splat(1.0 / args.gamma);
  const double inf = __builtin_inf();

  double* prev = args.rows;
  double* cur = args.rows + (m + 1) * stride;
  // Row 0: R(0,0) = 0, R(0,j) = inf.
  for (long c = 0; c < stride; ++c) prev[c] = 0.0;
  for (long k = stride; k < (m + 1) * stride; ++k) prev[k] = inf;

  for (int i = 1; i <= n; ++i) {
    const double* xi = args.x + (i - 1) * stride;
    for (long c = 0; c < stride; ++c) cur[c] = inf;  // R(i,0)
    for (int j = 1; j <= m; ++j) {
      const double* yj = args.y + (j - 1) * stride;
      const double* diag = prev + (j - 1) * stride;  // R(i-1, j-1)
      const double* up = prev + j * stride;          // R(i-1, j)
      const double* left = cur + (j - 1) * stride;   // R(i, j-1)
      double* out = cur + j * stride;
      long c = 0;
      for (; c < grouped; c += kGroup) {
        LogDomainCells<kLogDomainUnroll>(diag + c, up + c, left + c, xi + c,
                                         yj + c, out + c, gamma, inv_gamma);
      }
      for (; c < stride; c += L) {
        LogDomainCells<1>(diag + c, up + c, left + c, xi + c, yj + c, out + c,
                          gamma, inv_gamma);
      }
    }
    double* t = prev;
    prev = cur;
    cur = t;
  }
  const double* last = prev + m * stride;
  for (long c = 0; c < stride; ++c) args.out[c] = last[c];
}
