// Soft-DTW values used as regression targets (forward value only).
//
// A sequence is a row-major array of `frames x channels` doubles (channels
// contiguous within a frame). Every channel is an independent 1-D series:
//
//   d(i,j)  = (x[i][c] - y[j][c])^2
//   R(0,0)  = 0,  R(i,0) = R(0,j) = +inf  (i, j >= 1)
//   R(i,j)  = d(i,j) + softmin_g(R(i-1,j-1), R(i-1,j), R(i,j-1))
//   softmin_g(a,b,c) = -g * log(exp(-a/g) + exp(-b/g) + exp(-c/g))
//   sdtw(x,y)[c] = R(n,m)
//
// The fast path keeps two rolling rows and steps all channels of a pair
// together so the inner loop is a SIMD loop over channels. It runs the
// recursion on E = exp(-R/g) stored as mantissa x 2^exponent (one exp per
// cell, no log; scaled_kernel.inc), falling back to the log-domain recursion
// (two exp and a log per cell) when costs / gamma are too extreme for exact
// exponents. Both are compiled for several instruction sets and the best one
// the CPU supports is picked at run time. Results agree with the textbook
// recursion to about 1e-15 relative. See docs/performance.md ("Soft-DTW
// targets") for figures.
#ifndef MOTIONEDIT_MODEL_SOFTDTW_SOFTDTW_H_
#define MOTIONEDIT_MODEL_SOFTDTW_SOFTDTW_H_

#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "model/softdtw/target_mode.h"

namespace motionedit::softdtw {

// The SIMD variants of the recursion kernel.
enum class Isa {
  kAuto,      // the best variant this CPU supports
  kBaseline,  // the default target's vectors (SSE2 on x86-64); always available
  kAvx2,      // AVX2 + FMA (x86-64 builds only, CPUs that support both)
};

// "auto", "sse2" (or "generic" off x86-64), "avx2". Thread-safe.
std::string_view IsaName(Isa isa);

// Whether this build and this CPU can run `isa` (kAuto and kBaseline: always).
// Thread-safe.
bool IsaSupported(Isa isa);

// The variant kAuto resolves to on this CPU. Thread-safe.
Isa BestIsa();

// Options of SoftDtwTargets. A plain value type (thread-compatible).
struct Options {
  double gamma = 10.0;  // softmin temperature, finite and > 0
  TargetMode mode = TargetMode::kRaw;
  int num_threads = 0;   // worker threads; 0 = hardware concurrency
  Isa isa = Isa::kAuto;  // kernel variant (tests and benchmarks)
};

// Soft-DTW of x (n frames) against y (m frames), one value per channel.
// Errors (InvalidArgument): null pointers, n, m or channels <= 0, gamma <= 0 or
// not finite, a non-finite input value (the message names the sequence, frame
// and channel), or a result that overflowed; FailedPrecondition when `isa`
// is not supported here. Runs on the calling thread.
// Thread-safe: no shared state; inputs are only read.
absl::StatusOr<std::vector<double>> SoftDtw(const double* x, int n,
                                            const double* y, int m,
                                            int channels, double gamma,
                                            Isa isa = Isa::kAuto);

// One (x, y) pair of a batch; both have the same channel count. Not owning;
// a plain value type (thread-compatible).
struct SeriesPair {
  const double* x;
  int n;
  const double* y;
  int m;
};

// Targets for every pair in `options.mode`: result[p][c] for pair p, channel c.
//   raw:        sdtw(x,y)
//   divergence: sdtw(x,y) - (sdtw(x,x) + sdtw(y,y)) / 2
//   debiased:   sdtw(x,y) - sdtw(0_n, 0_m)   (all-zero sequences of the same
//               lengths; the same for every channel, and equal to
//               -gamma * log(number of alignment paths))
// Self terms and zero baselines are computed once per distinct sequence
// (same pointer and length) or length pair. Work is spread over
// `options.num_threads` threads (started and joined inside the call).
// Errors as SoftDtw, with the pair index in the message; InvalidArgument for
// a negative num_threads. An empty batch gives an empty result. Results are
// bit-identical to computing each term alone with SoftDtw, whatever the
// thread count. Thread-safe: no shared state; concurrent calls are independent.
absl::StatusOr<std::vector<std::vector<double>>> SoftDtwTargets(
    const std::vector<SeriesPair>& pairs, int channels, const Options& options);

// The textbook scalar recursion: one channel at a time, the full
// (n+1) x (m+1) matrix, std::exp / std::log with the min-shift trick. The
// baseline for benchmarks and an independent check in tests. Does not
// validate beyond returning an empty vector when a pointer is null or a size
// or gamma is not positive. Thread-safe: no shared state.
std::vector<double> SoftDtwScalarReference(const double* x, int n,
                                           const double* y, int m, int channels,
                                           double gamma);

}  // namespace motionedit::softdtw

#endif  // MOTIONEDIT_MODEL_SOFTDTW_SOFTDTW_H_
