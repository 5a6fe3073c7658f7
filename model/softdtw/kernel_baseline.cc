// The soft-DTW kernel for the default target (SSE2 vectors on x86-64, the
// architecture's default vectors elsewhere). Always available.
#define MOTIONEDIT_SDTW_NS baseline
#define MOTIONEDIT_SDTW_LANES 2
#include "model/softdtw/kernel_variant.inc"
