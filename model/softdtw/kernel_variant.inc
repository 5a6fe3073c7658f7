// Internal: one ISA variant of the soft-DTW kernels (kernel_baseline.cc,
// kernel_avx2.cc). The including file defines
//   MOTIONEDIT_SDTW_NS     the variant namespace (declared in kernel.h)
//   MOTIONEDIT_SDTW_LANES  doubles per vector for that ISA
// and includes nothing else with inline code (see kernel.h). Everything
// below except the two kernels is in an anonymous namespace.

#if !defined(MOTIONEDIT_SDTW_NS) || !defined(MOTIONEDIT_SDTW_LANES)
#error "define MOTIONEDIT_SDTW_NS and MOTIONEDIT_SDTW_LANES first"
#endif

#include "model/softdtw/kernel.h"

namespace motionedit::softdtw::internal::MOTIONEDIT_SDTW_NS {
namespace {

#include "model/softdtw/vec_math.inc"

static_assert(kChannelAlign % MOTIONEDIT_SDTW_LANES == 0,
              "stride must be a whole number of vectors");

// Vectors per unrolled step of each kernel: independent dependency chains
// interleaved in the instruction stream (measured best on Zen 1; the
// log-domain kernel has the longer chains).
inline constexpr int kScaledUnroll = 2;
inline constexpr int kLogDomainUnroll = 4;

}  // namespace

#include "model/softdtw/log_kernel.inc"
#include "model/softdtw/scaled_kernel.inc"

}  // namespace motionedit::softdtw::internal::MOTIONEDIT_SDTW_NS
