// The soft-DTW kernel built with -mavx2 -mfma (see CMakeLists.txt). Only
// called after dispatch.cc has checked that the CPU supports both.
#if !defined(__AVX2__) || !defined(__FMA__)
#error "kernel_avx2.cc must be compiled with -mavx2 -mfma"
#endif
#define MOTIONEDIT_SDTW_NS avx2
#define MOTIONEDIT_SDTW_LANES 4
#include "model/softdtw/kernel_variant.inc"
