// Internal: choosing the kernel variant at run time.
#ifndef MOTIONEDIT_MODEL_SOFTDTW_DISPATCH_H_
#define MOTIONEDIT_MODEL_SOFTDTW_DISPATCH_H_

#include "model/softdtw/kernel.h"
#include "model/softdtw/softdtw.h"

namespace motionedit::softdtw::internal {

// The kernels of one ISA variant.
struct KernelSet {
  KernelFn scaled;
  KernelFn log_domain;
};

// The kernels for `isa` (kAuto: the best supported), or nulls when this
// build or CPU cannot run it. Thread-safe.
KernelSet KernelsFor(Isa isa);

// Scratch doubles either kernel needs (two rolling rows).
inline constexpr long KernelRowsSize(long m, long stride) {
  return 4 * (m + 1) * stride;
}

// Whether ScaledKernel's exponents stay exact integers (below 2^50) for an
// n x m problem whose costs d(i,j) are all <= max_cost: a cell adds at most
// d / (g ln2) + 1/2 to the exponent for its cost and 3 for renormalising.
// False for infinite or NaN ratios. Thread-safe.
inline constexpr bool ScaledKernelApplies(int n, int m, double max_cost,
                                          double gamma) {
  const double per_cell = max_cost / (gamma * 0.6931471805599453) + 4.0;
  return per_cell * (static_cast<double>(n) + m) < 0x1p50;
}

// Which kernel SoftDtwWithKernel runs.
enum class KernelChoice { kAuto, kScaled, kLogDomain };

// SoftDtw (softdtw.h) with the kernel forced, for tests and the benchmark.
// kScaled where ScaledKernelApplies is false: FailedPrecondition.
// Thread-safe.
absl::StatusOr<std::vector<double>> SoftDtwWithKernel(const double* x, int n,
                                                      const double* y, int m,
                                                      int channels,
                                                      double gamma, Isa isa,
                                                      KernelChoice choice);

}  // namespace motionedit::softdtw::internal

#endif  // MOTIONEDIT_MODEL_SOFTDTW_DISPATCH_H_
