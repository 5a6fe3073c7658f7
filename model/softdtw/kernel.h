// Internal: the vectorised soft-DTW recursion, one entry point per ISA
// variant. Each variant is kernel_variant.inc compiled in its own translation
// unit with its own flags and namespace.
//
// This header is included by the ISA-specific translation units, so it must
// stay free of anything with inline or template code (no standard library
// containers, no Abseil): an inline function compiled with -mavx2 there could
// otherwise be the copy the linker keeps for the whole program.
#ifndef MOTIONEDIT_MODEL_SOFTDTW_KERNEL_H_
#define MOTIONEDIT_MODEL_SOFTDTW_KERNEL_H_

namespace motionedit::softdtw::internal {

// Every kernel processes channels in groups of this many doubles; `stride`
// below is a multiple of it.
inline constexpr int kChannelAlign = 4;

// One soft-DTW problem, inputs already laid out for the kernel.
struct KernelArgs {
  const double* x;  // n x stride, channels contiguous, padding lanes finite
  const double* y;  // m x stride
  int n;            // >= 1
  int m;            // >= 1
  int stride;       // channels rounded up to kChannelAlign
  double gamma;     // finite, > 0
  double* rows;     // scratch: 4 * (m + 1) * stride doubles
  double* out;      // receives R(n, m) for all `stride` lanes
};

using KernelFn = void (*)(const KernelArgs& args);

// Each ISA variant has both kernels. Thread-safe: they touch only `args`'
// buffers.
//   ScaledKernel     exp domain with explicit exponents: one exp per cell;
//                    valid when ScaledKernelApplies (dispatch.h).
//   LogDomainKernel  the log-domain recursion: two exp and a log per cell;
//                    any finite inputs.
namespace baseline {  // the default target's vectors (SSE2 on x86-64)
void ScaledKernel(const KernelArgs& args);
void LogDomainKernel(const KernelArgs& args);
}  // namespace baseline

namespace avx2 {  // AVX2 + FMA; x86-64 builds, CPUs with both only
void ScaledKernel(const KernelArgs& args);
void LogDomainKernel(const KernelArgs& args);
}  // namespace avx2

}  // namespace motionedit::softdtw::internal

#endif  // MOTIONEDIT_MODEL_SOFTDTW_KERNEL_H_
