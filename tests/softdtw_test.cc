// Tests for model/softdtw: exact path enumeration, the scalar reference, the
// ISA variants, target modes, batching/threading and input errors.
#include "model/softdtw/softdtw.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/softdtw/dispatch.h"

namespace motionedit::softdtw {
namespace {

using internal::KernelChoice;
using ::testing::HasSubstr;

// Sequences are frames x channels, row-major.
std::vector<double> RandomSequence(int frames, int channels, uint64_t seed,
                                   double lo = -1.0, double hi = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> dist(lo, hi);
  std::vector<double> v(static_cast<size_t>(frames) * channels);
  for (double& x : v) x = dist(rng);
  return v;
}

// Smooth values in [-1, 1], like 6D rotation features of a motion.
std::vector<double> SmoothSequence(int frames, int channels, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 6.283185307179586);
  std::uniform_real_distribution<double> freq(0.01, 0.08);
  std::vector<double> v(static_cast<size_t>(frames) * channels);
  for (int c = 0; c < channels; ++c) {
    const double p = phase(rng), f = freq(rng);
    for (int t = 0; t < frames; ++t) v[t * channels + c] = std::sin(f * t + p);
  }
  return v;
}

double At(const std::vector<double>& s, int frame, int channels, int c) {
  return s[static_cast<size_t>(frame) * channels + c];
}

// The cost of every monotone alignment path from (0,0) to (n-1,m-1) with
// steps (1,0), (0,1), (1,1), for channel c.
std::vector<double> AllPathCosts(const std::vector<double>& x, int n,
                                 const std::vector<double>& y, int m,
                                 int channels, int c) {
  std::vector<double> costs;
  std::function<void(int, int, double)> walk = [&](int i, int j, double acc) {
    const double d = At(x, i, channels, c) - At(y, j, channels, c);
    acc += d * d;
    if (i == n - 1 && j == m - 1) {
      costs.push_back(acc);
      return;
    }
    if (i + 1 < n) walk(i + 1, j, acc);
    if (j + 1 < m) walk(i, j + 1, acc);
    if (i + 1 < n && j + 1 < m) walk(i + 1, j + 1, acc);
  };
  walk(0, 0, 0.0);
  return costs;
}

// -gamma log sum_paths exp(-cost / gamma), shifted by the cheapest path.
double ExactSoftDtw(const std::vector<double>& costs, double gamma) {
  const double lo = *std::min_element(costs.begin(), costs.end());
  double sum = 0.0;
  for (double c : costs) sum += std::exp(-(c - lo) / gamma);
  return lo - gamma * std::log(sum);
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / v.size();
}

// Classic DTW (min over paths), channel c.
double ClassicDtw(const std::vector<double>& x, int n,
                  const std::vector<double>& y, int m, int channels, int c) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> r((n + 1) * (m + 1), inf);
  r[0] = 0.0;
  for (int i = 1; i <= n; ++i) {
    for (int j = 1; j <= m; ++j) {
      const double d = At(x, i - 1, channels, c) - At(y, j - 1, channels, c);
      r[i * (m + 1) + j] =
          d * d + std::min({r[(i - 1) * (m + 1) + j - 1],
                            r[(i - 1) * (m + 1) + j], r[i * (m + 1) + j - 1]});
    }
  }
  return r[n * (m + 1) + m];
}

// log of the number of alignment paths of an a x b grid (the Delannoy number
// D(a-1, b-1) = sum_k C(a-1,k) C(b-1,k) 2^k), via log-sum-exp.
double LogPathCount(int a, int b) {
  const int p = a - 1, q = b - 1;
  std::vector<double> terms;
  for (int k = 0; k <= std::min(p, q); ++k) {
    terms.push_back(std::lgamma(p + 1.0) - std::lgamma(k + 1.0) -
                    std::lgamma(p - k + 1.0) + std::lgamma(q + 1.0) -
                    std::lgamma(k + 1.0) - std::lgamma(q - k + 1.0) +
                    k * std::log(2.0));
  }
  const double hi = *std::max_element(terms.begin(), terms.end());
  double sum = 0.0;
  for (double t : terms) sum += std::exp(t - hi);
  return hi + std::log(sum);
}

double Tolerance(double ref) { return 1e-9 * std::max(1.0, std::abs(ref)); }

std::vector<double> Sdtw(const std::vector<double>& x, int n,
                         const std::vector<double>& y, int m, int channels,
                         double gamma, Isa isa = Isa::kAuto) {
  absl::StatusOr<std::vector<double>> r =
      SoftDtw(x.data(), n, y.data(), m, channels, gamma, isa);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() ? *r : std::vector<double>(channels, 0.0);
}

std::vector<Isa> SupportedIsas() {
  std::vector<Isa> isas = {Isa::kBaseline};
  if (IsaSupported(Isa::kAvx2)) isas.push_back(Isa::kAvx2);
  return isas;
}

// --- Target modes and ISA names ---------------------------------------------

TEST(TargetModeTest, ParsesTheThreeNames) {
  for (TargetMode mode :
       {TargetMode::kRaw, TargetMode::kDivergence, TargetMode::kDebiased}) {
    absl::StatusOr<TargetMode> parsed = ParseTargetMode(TargetModeName(mode));
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    EXPECT_EQ(*parsed, mode);
  }
  EXPECT_EQ(TargetModeName(TargetMode::kDebiased), "debiased");
}

TEST(TargetModeTest, RejectsUnknownNamesNamingThem) {
  for (const char* bad : {"", "Raw", "divergance", "debiased "}) {
    absl::StatusOr<TargetMode> parsed = ParseTargetMode(bad);
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(parsed.status().message()),
                HasSubstr("\"" + std::string(bad) + "\""));
  }
}

TEST(IsaTest, BaselineAlwaysAndBestIsSupported) {
  EXPECT_TRUE(IsaSupported(Isa::kBaseline));
  EXPECT_TRUE(IsaSupported(Isa::kAuto));
  EXPECT_TRUE(IsaSupported(BestIsa()));
  EXPECT_NE(BestIsa(), Isa::kAuto);
  EXPECT_EQ(IsaName(Isa::kAvx2), "avx2");
}

// --- Exactness
// ----------------------------------------------------------------

TEST(ScalarReferenceTest, MatchesPathEnumeration) {
  const int channels = 3;
  for (double gamma : {0.1, 1.0, 10.0}) {
    for (int n = 1; n <= 4; ++n) {
      for (int m = 1; m <= 4; ++m) {
        const auto x = RandomSequence(n, channels, 100 + n);
        const auto y = RandomSequence(m, channels, 200 + m);
        const std::vector<double> got =
            SoftDtwScalarReference(x.data(), n, y.data(), m, channels, gamma);
        ASSERT_EQ(got.size(), channels);
        for (int c = 0; c < channels; ++c) {
          const double want =
              ExactSoftDtw(AllPathCosts(x, n, y, m, channels, c), gamma);
          EXPECT_NEAR(got[c], want, Tolerance(want))
              << "gamma " << gamma << " " << n << "x" << m << " channel " << c;
        }
      }
    }
  }
}

// Every ISA variant this CPU runs, times both kernels.
struct KernelParam {
  Isa isa;
  KernelChoice kernel;
};

std::vector<KernelParam> AllKernels() {
  std::vector<KernelParam> params;
  for (Isa isa : SupportedIsas()) {
    params.push_back({isa, KernelChoice::kScaled});
    params.push_back({isa, KernelChoice::kLogDomain});
  }
  return params;
}

class KernelTest : public ::testing::TestWithParam<KernelParam> {
 protected:
  std::vector<double> Run(const std::vector<double>& x, int n,
                          const std::vector<double>& y, int m, int channels,
                          double gamma) {
    absl::StatusOr<std::vector<double>> r =
        internal::SoftDtwWithKernel(x.data(), n, y.data(), m, channels, gamma,
                                    GetParam().isa, GetParam().kernel);
    EXPECT_TRUE(r.ok()) << r.status();
    return r.ok() ? *r : std::vector<double>(channels, 0.0);
  }
};

INSTANTIATE_TEST_SUITE_P(SupportedIsas, KernelTest,
                         ::testing::ValuesIn(AllKernels()),
                         [](const ::testing::TestParamInfo<KernelParam>& info) {
                           return std::string(IsaName(info.param.isa)) +
                                  (info.param.kernel == KernelChoice::kScaled
                                       ? "_scaled"
                                       : "_log_domain");
                         });

TEST_P(KernelTest, MatchesPathEnumeration) {
  const int channels = 7;  // not a multiple of the vector width: padding lanes
  for (double gamma : {0.1, 1.0, 10.0}) {
    for (int n = 1; n <= 5; ++n) {
      for (int m = 1; m <= 4; ++m) {
        const auto x = RandomSequence(n, channels, 300 + 10 * n + m, -2, 2);
        const auto y = RandomSequence(m, channels, 400 + 10 * m + n, -2, 2);
        const std::vector<double> got = Run(x, n, y, m, channels, gamma);
        for (int c = 0; c < channels; ++c) {
          const double want =
              ExactSoftDtw(AllPathCosts(x, n, y, m, channels, c), gamma);
          EXPECT_NEAR(got[c], want, Tolerance(want))
              << "gamma " << gamma << " " << n << "x" << m << " channel " << c;
        }
      }
    }
  }
}

TEST_P(KernelTest, MatchesScalarReference) {
  struct Case {
    int n, m, channels;
    double gamma, scale;
  };
  for (const Case& k :
       {Case{40, 37, 126, 10.0, 1.0}, Case{33, 50, 9, 1.0, 3.0},
        Case{25, 25, 4, 0.01, 1.0}, Case{60, 1, 5, 100.0, 2.0},
        Case{1, 45, 6, 1e-4, 1.0}, Case{30, 20, 1, 0.5, 50.0}}) {
    const auto x = RandomSequence(k.n, k.channels, 7, -k.scale, k.scale);
    const auto y = RandomSequence(k.m, k.channels, 8, -k.scale, k.scale);
    const std::vector<double> want = SoftDtwScalarReference(
        x.data(), k.n, y.data(), k.m, k.channels, k.gamma);
    const std::vector<double> got = Run(x, k.n, y, k.m, k.channels, k.gamma);
    for (int c = 0; c < k.channels; ++c) {
      EXPECT_NEAR(got[c], want[c], Tolerance(want[c]))
          << k.n << "x" << k.m << " gamma " << k.gamma << " channel " << c;
    }
  }
}

TEST(KernelVariantsTest, AgreeWithEachOther) {
  const int n = 70, m = 64, channels = 126;
  const auto x = SmoothSequence(n, channels, 1);
  const auto y = SmoothSequence(m, channels, 2);
  const auto base =
      *internal::SoftDtwWithKernel(x.data(), n, y.data(), m, channels, 10.0,
                                   Isa::kBaseline, KernelChoice::kLogDomain);
  for (const KernelParam& p : AllKernels()) {
    const auto got = *internal::SoftDtwWithKernel(
        x.data(), n, y.data(), m, channels, 10.0, p.isa, p.kernel);
    for (int c = 0; c < channels; ++c) {
      EXPECT_NEAR(got[c], base[c], 1e-12 * std::abs(base[c]))
          << IsaName(p.isa) << " channel " << c;
    }
  }
}

// Costs / gamma so large that the scaled kernel's exponents would not stay
// exact: SoftDtw falls back to the log-domain kernel, which still matches
// the reference (and DTW, at such a small gamma).
TEST(KernelSelectionTest, ExtremeCostOverGammaFallsBackToLogDomain) {
  const int n = 30, m = 24, channels = 5;
  const double gamma = 1e-13;
  const auto x = RandomSequence(n, channels, 71, -10, 10);
  const auto y = RandomSequence(m, channels, 72, -10, 10);
  ASSERT_FALSE(internal::ScaledKernelApplies(n, m, 400.0, gamma));
  const auto forced =
      internal::SoftDtwWithKernel(x.data(), n, y.data(), m, channels, gamma,
                                  Isa::kAuto, KernelChoice::kScaled);
  ASSERT_FALSE(forced.ok());
  EXPECT_EQ(forced.status().code(), absl::StatusCode::kFailedPrecondition);

  const auto got = Sdtw(x, n, y, m, channels, gamma);
  const auto want =
      SoftDtwScalarReference(x.data(), n, y.data(), m, channels, gamma);
  for (int c = 0; c < channels; ++c) {
    EXPECT_NEAR(got[c], want[c], Tolerance(want[c])) << c;
    EXPECT_NEAR(got[c], ClassicDtw(x, n, y, m, channels, c), 1e-9) << c;
  }
  EXPECT_TRUE(internal::ScaledKernelApplies(300, 300, 16.0, 1e-3));
}

// --- Properties
// ----------------------------------------------------------------

TEST(SoftDtwTest, ZeroSequencesGiveMinusGammaLogPathCount) {
  const int channels = 6;
  for (int n : {1, 2, 7, 40}) {
    for (int m : {1, 3, 40, 61}) {
      const std::vector<double> zx(n * channels, 0.0), zy(m * channels, 0.0);
      const auto v = Sdtw(zx, n, zy, m, channels, 10.0);
      const double want = -10.0 * LogPathCount(n, m);
      for (int c = 0; c < channels; ++c) {
        EXPECT_NEAR(v[c], want, Tolerance(want)) << n << "x" << m;
      }
    }
  }
}

// The pitfall in DESIGN.md: at gamma = 10 the raw value of 300x300 frames is
// the length term, -10 log D(299, 299) = -5236.53..., plus comparatively
// little: a few units for an edit of the same motion, a few hundred for
// unrelated motions.
TEST(SoftDtwTest, RawAtGamma10IsDominatedByTheLengthTerm) {
  const int n = 300, m = 300, channels = 6;
  const std::vector<double> zeros(n * channels, 0.0);
  const double zero = Sdtw(zeros, n, zeros, m, channels, 10.0)[0];
  EXPECT_NEAR(zero, -10.0 * LogPathCount(n, m), 1e-8);
  EXPECT_NEAR(zero, -5236.5337, 1e-3);

  const auto x = SmoothSequence(n, channels, 11);
  auto edit = x;  // the same motion with a small smooth change
  const auto delta = SmoothSequence(m, channels, 13);
  for (size_t k = 0; k < edit.size(); ++k) edit[k] += 0.1 * delta[k];
  const auto other = SmoothSequence(m, channels, 12);
  const auto raw_edit = Sdtw(x, n, edit, m, channels, 10.0);
  const auto raw_other = Sdtw(x, n, other, m, channels, 10.0);
  for (int c = 0; c < channels; ++c) {
    EXPECT_GT(raw_edit[c] - zero, 0.0) << c;
    EXPECT_LT(raw_edit[c] - zero, 0.01 * std::abs(zero)) << c;
    EXPECT_GT(raw_other[c] - zero, raw_edit[c] - zero) << c;
    EXPECT_LT(raw_other[c] - zero, 0.15 * std::abs(zero)) << c;
  }
}

TEST(SoftDtwTest, DivergenceOfASequenceWithItselfIsZero) {
  const int n = 31, channels = 126;
  const auto x = SmoothSequence(n, channels, 5);
  const auto copy = x;  // a different pointer: self terms computed separately
  Options options;
  options.mode = TargetMode::kDivergence;
  for (double gamma : {1e-3, 1.0, 10.0}) {
    options.gamma = gamma;
    auto targets = SoftDtwTargets(
        {{x.data(), n, x.data(), n}, {x.data(), n, copy.data(), n}}, channels,
        options);
    ASSERT_TRUE(targets.ok()) << targets.status();
    for (const auto& pair : *targets) {
      for (double v : pair) EXPECT_EQ(v, 0.0);
    }
  }
}

// debiased = sdtw(x,y) + g log D. Since min <= softmin and by Jensen,
//   DTW(x,y) <= debiased(x,y) <= mean cost over all paths,
// so debiased(x, x) >= 0 for equal lengths (divergence(x, x) is 0 instead),
// and debiased is 0 whenever every path costs 0 (e.g. equal constants).
TEST(SoftDtwTest, DebiasedIsBetweenDtwAndMeanPathCost) {
  const int channels = 5;
  Options options;
  options.mode = TargetMode::kDebiased;
  for (double gamma : {0.1, 1.0, 10.0}) {
    options.gamma = gamma;
    for (int n = 1; n <= 5; ++n) {
      for (int m = 1; m <= 5; ++m) {
        const auto x = RandomSequence(n, channels, 500 + n);
        const auto y = RandomSequence(m, channels, 600 + m);
        auto targets = SoftDtwTargets(
            {{x.data(), n, y.data(), m}, {x.data(), n, x.data(), n}}, channels,
            options);
        ASSERT_TRUE(targets.ok()) << targets.status();
        for (int c = 0; c < channels; ++c) {
          const double xy = (*targets)[0][c], xx = (*targets)[1][c];
          const auto costs_xy = AllPathCosts(x, n, y, m, channels, c);
          const auto costs_xx = AllPathCosts(x, n, x, n, channels, c);
          const double slack = 1e-9 * std::max(1.0, Mean(costs_xy));
          EXPECT_GE(xy, ClassicDtw(x, n, y, m, channels, c) - slack);
          EXPECT_LE(xy, Mean(costs_xy) + slack);
          EXPECT_GE(xx, -1e-9);
          EXPECT_LE(xx, Mean(costs_xx) + slack);
        }
      }
    }
  }
}

TEST(SoftDtwTest, DebiasedIsZeroForEqualConstantsAndShiftInvariant) {
  const int n = 23, m = 17, channels = 6;
  std::vector<double> cx(n * channels), cy(m * channels);
  for (int t = 0; t < n; ++t)
    for (int c = 0; c < channels; ++c) cx[t * channels + c] = 0.25 * c - 0.5;
  for (int t = 0; t < m; ++t)
    for (int c = 0; c < channels; ++c) cy[t * channels + c] = 0.25 * c - 0.5;
  const auto x = SmoothSequence(n, channels, 21);
  const auto y = SmoothSequence(m, channels, 22);
  auto xs = x, ys = y;
  for (double& v : xs) v += 0.75;
  for (double& v : ys) v += 0.75;
  Options options;
  options.mode = TargetMode::kDebiased;
  options.gamma = 2.0;
  auto targets = SoftDtwTargets({{cx.data(), n, cy.data(), m},
                                 {x.data(), n, y.data(), m},
                                 {xs.data(), n, ys.data(), m}},
                                channels, options);
  ASSERT_TRUE(targets.ok()) << targets.status();
  for (int c = 0; c < channels; ++c) {
    EXPECT_NEAR((*targets)[0][c], 0.0, 1e-9);
    EXPECT_NEAR((*targets)[2][c], (*targets)[1][c], 1e-9);
    EXPECT_GT((*targets)[1][c], 0.0);
  }
}

// At gamma -> 0 soft-DTW tends to DTW: DTW - g log D <= sdtw <= DTW.
// Repeating frame i of x leaves DTW unchanged exactly when some optimal path
// matches x_i to two or more frames of y (the copies split that run; in
// general DTW can only grow). With m > n every path does that for some i.
// Soft-DTW at small gamma inherits the invariance up to g log D.
TEST(SoftDtwTest, RepeatingAFrameBarelyMattersForSmallGamma) {
  const int n = 20, m = 26, channels = 4;
  const double gamma = 1e-3;
  const auto x = RandomSequence(n, channels, 31);
  const auto y = RandomSequence(m, channels, 32);
  const auto v = Sdtw(x, n, y, m, channels, gamma);
  for (int c = 0; c < channels; ++c) {
    const double dtw = ClassicDtw(x, n, y, m, channels, c);
    EXPECT_LE(v[c], dtw + 1e-9);
    EXPECT_GE(v[c], dtw - gamma * LogPathCount(n, m));
  }
  std::vector<int> invariant_frames(channels, 0);
  for (int i = 0; i < n; ++i) {
    std::vector<double> dup(x.begin(), x.begin() + (i + 1) * channels);
    dup.insert(dup.end(), x.begin() + i * channels, x.end());  // frame i twice
    const auto vd = Sdtw(dup, n + 1, y, m, channels, gamma);
    const double slack = gamma * LogPathCount(n + 1, m);  // ~0.035
    for (int c = 0; c < channels; ++c) {
      const double dtw = ClassicDtw(x, n, y, m, channels, c);
      const double dtw_dup = ClassicDtw(dup, n + 1, y, m, channels, c);
      EXPECT_GE(dtw_dup, dtw - 1e-12);
      EXPECT_LE(vd[c], dtw_dup + 1e-9);
      EXPECT_GE(vd[c], dtw_dup - slack);
      if (std::abs(dtw_dup - dtw) <= 1e-12 * dtw) {
        ++invariant_frames[c];
        EXPECT_NEAR(vd[c], v[c], slack) << "frame " << i << " channel " << c;
      }
    }
  }
  for (int c = 0; c < channels; ++c) EXPECT_GT(invariant_frames[c], 0) << c;

  // A time warp of x is at DTW distance 0 from x, and soft-DTW nearly so.
  std::vector<double> warped;
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < 1 + i % 3; ++r) {
      warped.insert(warped.end(), x.begin() + i * channels,
                    x.begin() + (i + 1) * channels);
    }
  }
  const int nw = static_cast<int>(warped.size()) / channels;
  const auto vw = Sdtw(x, n, warped, nw, channels, gamma);
  for (int c = 0; c < channels; ++c) {
    EXPECT_LE(vw[c], 1e-12);
    EXPECT_GE(vw[c], -gamma * LogPathCount(n, nw));
  }
}

// --- Batching and threads
// --------------------------------------------------------

TEST(SoftDtwTargetsTest, BatchAndThreadsMatchOneByOne) {
  const int channels = 126;
  std::vector<std::vector<double>> seqs;
  std::vector<int> lengths = {12, 30, 7, 30, 19, 1, 25};
  for (size_t k = 0; k < lengths.size(); ++k) {
    seqs.push_back(SmoothSequence(lengths[k], channels, 40 + k));
  }
  // Some sequences appear in several pairs (shared self terms), some pairs
  // share lengths (shared zero baselines).
  std::vector<SeriesPair> pairs;
  const int index_pairs[][2] = {{0, 1}, {1, 2}, {3, 1}, {0, 0}, {4, 5},
                                {6, 3}, {2, 6}, {5, 5}, {1, 0}, {3, 4}};
  for (const auto& ip : index_pairs) {
    pairs.push_back({seqs[ip[0]].data(), lengths[ip[0]], seqs[ip[1]].data(),
                     lengths[ip[1]]});
  }
  const double gamma = 3.0;
  for (TargetMode mode :
       {TargetMode::kRaw, TargetMode::kDivergence, TargetMode::kDebiased}) {
    std::vector<std::vector<double>> want;
    for (const SeriesPair& p : pairs) {
      auto xy = SoftDtw(p.x, p.n, p.y, p.m, channels, gamma);
      ASSERT_TRUE(xy.ok());
      if (mode == TargetMode::kDivergence) {
        auto xx = SoftDtw(p.x, p.n, p.x, p.n, channels, gamma);
        auto yy = SoftDtw(p.y, p.m, p.y, p.m, channels, gamma);
        for (int c = 0; c < channels; ++c) {
          (*xy)[c] -= 0.5 * ((*xx)[c] + (*yy)[c]);
        }
      } else if (mode == TargetMode::kDebiased) {
        const std::vector<double> zx(p.n, 0.0), zy(p.m, 0.0);
        const double zero =
            (*SoftDtw(zx.data(), p.n, zy.data(), p.m, 1, gamma))[0];
        for (double& v : *xy) v -= zero;
      }
      want.push_back(*xy);
    }
    for (int threads : {1, 2, 3, 0}) {
      Options options;
      options.gamma = gamma;
      options.mode = mode;
      options.num_threads = threads;
      auto got = SoftDtwTargets(pairs, channels, options);
      ASSERT_TRUE(got.ok()) << got.status();
      ASSERT_EQ(got->size(), pairs.size());
      for (size_t p = 0; p < pairs.size(); ++p) {
        // Bit-identical: the same kernel on the same inputs.
        EXPECT_EQ((*got)[p], want[p])
            << TargetModeName(mode) << " threads " << threads << " pair " << p;
      }
    }
  }
}

TEST(SoftDtwTargetsTest, EmptyBatchGivesEmptyResult) {
  auto got = SoftDtwTargets({}, 126, Options{});
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_TRUE(got->empty());
}

// --- Errors
// ------------------------------------------------------------------------

void ExpectInvalid(const absl::StatusOr<std::vector<double>>& r,
                   const std::vector<std::string>& parts) {
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  for (const std::string& part : parts) {
    EXPECT_THAT(std::string(r.status().message()), HasSubstr(part));
  }
}

TEST(SoftDtwErrorsTest, RejectsBadArguments) {
  const auto x = RandomSequence(4, 3, 1);
  const auto y = RandomSequence(5, 3, 2);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  ExpectInvalid(SoftDtw(x.data(), 0, y.data(), 5, 3, 1.0), {"x", "frames"});
  ExpectInvalid(SoftDtw(x.data(), 4, y.data(), -2, 3, 1.0), {"y", "frames"});
  ExpectInvalid(SoftDtw(x.data(), 4, y.data(), 5, 0, 1.0), {"channel"});
  ExpectInvalid(SoftDtw(nullptr, 4, y.data(), 5, 3, 1.0), {"x", "null"});
  ExpectInvalid(SoftDtw(x.data(), 4, nullptr, 5, 3, 1.0), {"y", "null"});
  for (double gamma : {0.0, -1.0, nan, inf}) {
    ExpectInvalid(SoftDtw(x.data(), 4, y.data(), 5, 3, gamma), {"gamma"});
  }
}

TEST(SoftDtwErrorsTest, NamesTheNonFiniteValue) {
  auto x = RandomSequence(4, 3, 1);
  auto y = RandomSequence(5, 3, 2);
  y[2 * 3 + 1] = std::numeric_limits<double>::quiet_NaN();
  ExpectInvalid(SoftDtw(x.data(), 4, y.data(), 5, 3, 1.0),
                {"sequence y", "frame 2", "channel 1"});
  x[3 * 3 + 2] = -std::numeric_limits<double>::infinity();
  ExpectInvalid(SoftDtw(x.data(), 4, y.data(), 5, 3, 1.0),
                {"sequence x", "frame 3", "channel 2"});
}

TEST(SoftDtwErrorsTest, ReportsOverflow) {
  const std::vector<double> x = {1e200, -1e200}, y = {-1e200, 1e200};
  ExpectInvalid(SoftDtw(x.data(), 2, y.data(), 2, 1, 1.0), {"overflow"});
}

TEST(SoftDtwErrorsTest, BatchErrorsNameThePair) {
  const auto x = RandomSequence(4, 3, 1);
  auto y = RandomSequence(5, 3, 2);
  y[7] = std::numeric_limits<double>::infinity();
  Options options;
  auto r = SoftDtwTargets(
      {{x.data(), 4, x.data(), 4}, {x.data(), 4, y.data(), 5}}, 3, options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("pair 1"));
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("frame 2"));

  r = SoftDtwTargets({{x.data(), 4, nullptr, 4}}, 3, options);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("pair 0"));

  options.num_threads = -1;
  r = SoftDtwTargets({{x.data(), 4, x.data(), 4}}, 3, options);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("num_threads"));

  options = Options{};
  options.gamma = 0.0;
  EXPECT_FALSE(SoftDtwTargets({{x.data(), 4, x.data(), 4}}, 3, options).ok());
  EXPECT_FALSE(SoftDtwTargets({{x.data(), 4, x.data(), 4}}, 0, Options{}).ok());
}

TEST(SoftDtwErrorsTest, UnsupportedIsaIsAFailedPrecondition) {
  if (IsaSupported(Isa::kAvx2)) GTEST_SKIP() << "AVX2+FMA available here";
  const auto x = RandomSequence(4, 3, 1);
  auto r = SoftDtw(x.data(), 4, x.data(), 4, 3, 1.0, Isa::kAvx2);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(ScalarReferenceTest, ReturnsEmptyOnInvalidInput) {
  const auto x = RandomSequence(4, 3, 1);
  EXPECT_TRUE(SoftDtwScalarReference(nullptr, 4, x.data(), 4, 3, 1.0).empty());
  EXPECT_TRUE(SoftDtwScalarReference(x.data(), 0, x.data(), 4, 3, 1.0).empty());
  EXPECT_TRUE(SoftDtwScalarReference(x.data(), 4, x.data(), 4, 3, 0.0).empty());
}

}  // namespace
}  // namespace motionedit::softdtw
