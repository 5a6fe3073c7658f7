// Internal: exp and log on SIMD vectors of doubles, written with GCC/Clang
// vector extensions so the same source compiles for every ISA variant.
// Included by kernel_body.inc inside a variant namespace and an anonymous
// namespace, so every function here is local to its translation unit.
//
// Requires, before inclusion: MOTIONEDIT_SDTW_LANES (doubles per vector).
//
// The functions work on U independent vectors at once, stage by stage, so
// the instruction stream interleaves U dependency chains (the kernel is
// otherwise latency-bound). Polynomials use Estrin's scheme for the same
// reason. Both cover only the ranges the soft-DTW kernel needs and are
// accurate to about one ulp there.

typedef double VecD __attribute__((vector_size(MOTIONEDIT_SDTW_LANES * 8)));
// Bit patterns. Unsigned, so integer arithmetic on them wraps.
typedef unsigned long long VecU
    __attribute__((vector_size(MOTIONEDIT_SDTW_LANES * 8)));

#define MOTIONEDIT_SDTW_EACH \
  _Pragma("GCC unroll 16") for (int u = 0; u < U; ++u)

inline VecD Splat(double v) {
  VecD r;
  for (int k = 0; k < MOTIONEDIT_SDTW_LANES; ++k) r[k] = v;
  return r;
}

inline VecD Load(const double* p) {
  VecD v;
  __builtin_memcpy(&v, p, sizeof(v));
  return v;
}

inline void Store(double* p, VecD v) { __builtin_memcpy(p, &v, sizeof(v)); }

// Lane-wise min / max; the forms map to minpd / maxpd.
inline VecD Min(VecD a, VecD b) { return a < b ? a : b; }
inline VecD Max(VecD a, VecD b) { return a > b ? a : b; }

// r[u] <- exp(r[u]) for |r| <= ln2 / 2: the Taylor series to degree 12
// (truncation < 2e-16 relative) by Estrin's scheme.
template <int U>
inline void ExpReduced(VecD (&r)[U]) {
  VecD r2[U], r4[U], r8[U];
  MOTIONEDIT_SDTW_EACH { r2[u] = r[u] * r[u]; }
  MOTIONEDIT_SDTW_EACH { r4[u] = r2[u] * r2[u]; }
  MOTIONEDIT_SDTW_EACH { r8[u] = r4[u] * r4[u]; }
  MOTIONEDIT_SDTW_EACH {
    // Coefficients 1/k!, k = 0..12.
    const VecD c01 = Splat(1.0) + r[u];
    const VecD c23 = Splat(1.0 / 2) + r[u] * Splat(1.0 / 6);
    const VecD c45 = Splat(1.0 / 24) + r[u] * Splat(1.0 / 120);
    const VecD c67 = Splat(1.0 / 720) + r[u] * Splat(1.0 / 5040);
    const VecD c89 = Splat(1.0 / 40320) + r[u] * Splat(1.0 / 362880);
    const VecD c1011 = Splat(1.0 / 3628800) + r[u] * Splat(1.0 / 39916800);
    const VecD c12 = Splat(1.0 / 479001600);
    const VecD c03 = c01 + r2[u] * c23;
    const VecD c47 = c45 + r2[u] * c67;
    const VecD c811 = c89 + r2[u] * c1011;
    const VecD c07 = c03 + r4[u] * c47;
    const VecD c812 = c811 + r4[u] * c12;
    r[u] = c07 + r8[u] * c812;
  }
}

// 1.5 * 2^52: adding it rounds a double of magnitude < 2^51 to an integer,
// which then sits in the low mantissa bits.
inline VecD RoundMagic() { return Splat(0x1.8p52); }
inline unsigned long long RoundMagicBits() { return 0x4338000000000000ULL; }

inline constexpr double kLn2Hi = 0x1.62e42fee00000p-1;  // k * kLn2Hi exact
inline constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;
inline constexpr double kLn2 = 0x1.62e42fefa39efp-1;

// t[u] <- exp(t[u]) for t <= 0. Arguments below -60 (including -inf, and
// NaN) are treated as -60: exp(-60) ~ 1e-26 is far below one ulp of the sums
// it is added to (>= 1), so the kernel's result does not change.
// t = k ln2 + r with k = round(t / ln2), |r| <= ln2 / 2, ln2 split in two
// parts; 2^k is added to the exponent bits of exp(r).
template <int U>
inline void ExpNonPositive(VecD (&t)[U]) {
  const VecD lower = Splat(-60.0);
  const VecD magic = RoundMagic();
  VecD shifted[U], r[U];
  MOTIONEDIT_SDTW_EACH {
    t[u] = Max(t[u], lower);  // NaN -> lower as well (maxpd semantics)
    shifted[u] = t[u] * Splat(0x1.71547652b82fep0) + magic;  // t / ln2
    const VecD k = shifted[u] - magic;
    r[u] = t[u] - k * Splat(kLn2Hi);
    r[u] = r[u] - k * Splat(kLn2Lo);
  }
  ExpReduced(r);
  MOTIONEDIT_SDTW_EACH {
    // k in [-87, 0] as an integer.
    const VecU k_int = (VecU)shifted[u] - (VecU)magic;
    t[u] = (VecD)((VecU)r[u] + (k_int << 52));
  }
}

// s[u] <- log(s[u]) for s in [1, 4).
//
// s = 2^k f with k in {0, 1, 2} and f in [sqrt(1/2), sqrt(2)];
// log f = 2 atanh(z), z = (f - 1) / (f + 1), |z| <= 0.1716, by its series to
// z^19 (truncation < 3e-17 relative).
template <int U>
inline void LogOneToFour(VecD (&s)[U]) {
  const VecD sqrt2 = Splat(0x1.6a09e667f3bcdp0);
  const VecD half = Splat(0.5);
  const VecD one = Splat(1.0);
  const VecD zero = Splat(0.0);
  VecD k[U], z[U], w[U], w2[U], w4[U], w8[U];
  MOTIONEDIT_SDTW_EACH {
    VecD f = s[u];
    const auto big1 = f > sqrt2;
    f = big1 ? f * half : f;
    const auto big2 = f > sqrt2;
    f = big2 ? f * half : f;
    k[u] = (big1 ? one : zero) + (big2 ? one : zero);
    z[u] = (f - one) / (f + one);
  }
  MOTIONEDIT_SDTW_EACH { w[u] = z[u] * z[u]; }
  MOTIONEDIT_SDTW_EACH { w2[u] = w[u] * w[u]; }
  MOTIONEDIT_SDTW_EACH { w4[u] = w2[u] * w2[u]; }
  MOTIONEDIT_SDTW_EACH { w8[u] = w4[u] * w4[u]; }
  MOTIONEDIT_SDTW_EACH {
    // Estrin: coefficients 1/(2j+1), j = 0..9, in w = z^2.
    const VecD c01 = one + w[u] * Splat(1.0 / 3);
    const VecD c23 = Splat(1.0 / 5) + w[u] * Splat(1.0 / 7);
    const VecD c45 = Splat(1.0 / 9) + w[u] * Splat(1.0 / 11);
    const VecD c67 = Splat(1.0 / 13) + w[u] * Splat(1.0 / 15);
    const VecD c89 = Splat(1.0 / 17) + w[u] * Splat(1.0 / 19);
    const VecD c03 = c01 + w2[u] * c23;
    const VecD c47 = c45 + w2[u] * c67;
    const VecD c07 = c03 + w4[u] * c47;
    const VecD q = c07 + w8[u] * c89;
    const VecD log_f = Splat(2.0) * z[u] * q;
    s[u] = k[u] * Splat(kLn2Hi) + (log_f + k[u] * Splat(kLn2Lo));
  }
}
