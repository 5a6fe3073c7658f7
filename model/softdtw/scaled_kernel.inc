// Internal: the fast soft-DTW kernel, in the exponential domain with an
// explicit exponent. Part of kernel_variant.inc, compiled once per ISA.
//
// With E(i,j) = exp(-R(i,j) / g) the recursion is a sum of products,
//   E(i,j) = exp(-d(i,j) / g) * (E(i-1,j-1) + E(i-1,j) + E(i,j-1)),
// E(0,0) = 1, E(i,0) = E(0,j) = 0, and R(n,m) = -g log E(n,m). E leaves the
// range of a double at once (e^523 for 300x300 zero sequences at g = 10,
// e^-5000 for costs of 5 at g = 1e-3), so every E is stored as M * 2^K:
// M in [1, 2) and K an integer held in a double. A cell then costs one exp
// and no log: the three predecessors are scaled to the largest K by exponent
// arithmetic, summed, multiplied by exp(-d / g) (itself split into 2^k and
// a mantissa) and renormalised. The terms are all positive, so nothing
// cancels: the relative error of E(n,m) grows like (n + m) ulp, i.e. R(n,m)
// is accurate to a few g (n + m) ulp(1) absolute.
//
// Valid while every K stays an exact integer below 2^50 in magnitude: the
// caller checks ScaledKernelApplies (dispatch.h) and uses LogDomainKernel
// otherwise.
//
// Layout: a row is (m + 1) cells of 2 * stride doubles, the stride
// mantissas M then the stride exponents K.

namespace {

// E = 0 is stored as M = 1, K = kZeroExponent: any finite value far below
// every real K works, because 2^(K - Kmax) is clamped at 2^-1022, which is
// far below one ulp of the sums it is added to (>= 1).
inline constexpr double kZeroExponent = -1e300;

// M * 2^delta for M in [1, 2) and integer-valued delta <= 0, as
// M * 2^-1022 below -1022: delta is added to M's exponent field. (The magic
// number's own bits vanish in the shift, leaving delta in two's complement
// in the top 12 bits.)
inline VecD ScaleDown(VecD mantissa, VecD delta) {
  delta = Max(delta, Splat(-1022.0));
  const VecU shifted = (VecU)(delta + RoundMagic()) << 52;
  return (VecD)((VecU)mantissa + shifted);
}

template <int U>
inline void ScaledCells(const double* diag, const double* up,
                        const double* left, const double* xi, const double* yj,
                        double* out, long stride, VecD neg_inv_gamma_ln2) {
  constexpr int L = MOTIONEDIT_SDTW_LANES;
  const VecD magic = RoundMagic();
  VecD r[U], k_cost[U];
  MOTIONEDIT_SDTW_EACH {
    const VecD diff = Load(xi + u * L) - Load(yj + u * L);
    // -d / g in units of ln2, split into an integer and a remainder.
    const VecD t = diff * diff * neg_inv_gamma_ln2;
    k_cost[u] = (t + magic) - magic;
    r[u] = (t - k_cost[u]) * Splat(kLn2);  // |r| <= ln2 / 2
  }
  VecD k_max[U], sum[U];
  MOTIONEDIT_SDTW_EACH {
    const VecD ka = Load(diag + stride + u * L);
    const VecD kb = Load(up + stride + u * L);
    const VecD kl = Load(left + stride + u * L);
    k_max[u] = Max(ka, Max(kb, kl));
    sum[u] = ScaleDown(Load(diag + u * L), ka - k_max[u]) +
             ScaleDown(Load(up + u * L), kb - k_max[u]) +
             ScaleDown(Load(left + u * L), kl - k_max[u]);
  }
  ExpReduced(r);  // r <- exp(r), in [0.70, 1.42]
  MOTIONEDIT_SDTW_EACH {
    // sum >= 1 (the largest term is M >= 1 times 1) and < 6, so the product
    // is a normal number in [0.70, 8.5]: exponent field minus 1023 in -1..3.
    const VecU bits = (VecU)(r[u] * sum[u]);
    const VecU exponent_field = bits >> 52;
    const VecD e = (VecD)(exponent_field + (RoundMagicBits() - 1023)) - magic;
    const VecU mantissa =
        (bits & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL;
    Store(out + u * L, (VecD)mantissa);
    Store(out + stride + u * L, k_cost[u] + k_max[u] + e);
  }
}

}  // namespace

void ScaledKernel(const KernelArgs& args) {
  constexpr long L = MOTIONEDIT_SDTW_LANES;
  constexpr long kGroup = kScaledUnroll * L;  // channels per unrolled step
  const int n = args.n;
  const int m = args.m;
  const long stride = args.stride;
  const long cell = 2 * stride;
  const long grouped = stride / kGroup * kGroup;
  const VecD neg_inv_gamma_ln2 = Splat(-1.0 / (args.gamma * kLn2));

  double* prev = args.rows;
  double* cur = args.rows + (m + 1) * cell;
  // Row 0: E(0,0) = 1, E(0,j) = 0.
  for (long c = 0; c < stride; ++c) {
    prev[c] = 1.0;
    prev[stride + c] = 0.0;
  }
  for (long j = 1; j <= m; ++j) {
    for (long c = 0; c < stride; ++c) {
      prev[j * cell + c] = 1.0;
      prev[j * cell + stride + c] = kZeroExponent;
    }
  }

  for (int i = 1; i <= n; ++i) {
    const double* xi = args.x + (i - 1) * stride;
    for (long c = 0; c < stride; ++c) {  // E(i,0) = 0
      cur[c] = 1.0;
      cur[stride + c] = kZeroExponent;
    }
    for (int j = 1; j <= m; ++j) {
      const double* yj = args.y + (j - 1) * stride;
      const double* diag = prev + (j - 1) * cell;  // E(i-1, j-1)
      const double* up = prev + j * cell;          // E(i-1, j)
      const double* left = cur + (j - 1) * cell;   // E(i, j-1)
      double* out = cur + j * cell;
      long c = 0;
      for (; c < grouped; c += kGroup) {
        ScaledCells<kScaledUnroll>(diag + c, up + c, left + c, xi + c, yj + c,
                                   out + c, stride, neg_inv_gamma_ln2);
      }
      for (; c < stride; c += L) {
        ScaledCells<1>(diag + c, up + c, left + c, xi + c, yj + c, out + c,
                       stride, neg_inv_gamma_ln2);
      }
    }
    double* t = prev;
    prev = cur;
    cur = t;
  }
  // R = -g log(M 2^K) = -g (log M + K ln2).
  const double* last = prev + m * cell;
  for (long c = 0; c < stride; ++c) {
    const double k = last[stride + c];
    args.out[c] =
        -args.gamma * (k * kLn2Hi + (__builtin_log(last[c]) + k * kLn2Lo));
  }
}
