#include "model/softdtw/dispatch.h"

namespace motionedit::softdtw {
namespace {

bool CpuHasAvx2Fma() {
#if defined(MOTIONEDIT_SOFTDTW_HAVE_AVX2) && \
    (defined(__GNUC__) || defined(__clang__))
  // Evaluated once; __builtin_cpu_supports also checks that the OS saves
  // the YMM state.
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return has;
#else
  return false;
#endif
}

}  // namespace

std::string_view IsaName(Isa isa) {
  switch (isa) {
    case Isa::kAuto:
      return "auto";
    case Isa::kBaseline:
#if defined(__x86_64__) || defined(_M_X64)
      return "sse2";
#else
      return "generic";
#endif
    case Isa::kAvx2:
      return "avx2";
  }
  return "unknown";
}

bool IsaSupported(Isa isa) {
  switch (isa) {
    case Isa::kAuto:
    case Isa::kBaseline:
      return true;
    case Isa::kAvx2:
      return CpuHasAvx2Fma();
  }
  return false;
}

Isa BestIsa() { return CpuHasAvx2Fma() ? Isa::kAvx2 : Isa::kBaseline; }

namespace internal {

KernelSet KernelsFor(Isa isa) {
  if (isa == Isa::kAuto) isa = BestIsa();
  switch (isa) {
    case Isa::kBaseline:
      return {&baseline::ScaledKernel, &baseline::LogDomainKernel};
    case Isa::kAvx2:
#if defined(MOTIONEDIT_SOFTDTW_HAVE_AVX2)
      if (CpuHasAvx2Fma()) return {&avx2::ScaledKernel, &avx2::LogDomainKernel};
#endif
      return {nullptr, nullptr};
    case Isa::kAuto:
      break;
  }
  return {nullptr, nullptr};
}

}  // namespace internal
}  // namespace motionedit::softdtw
