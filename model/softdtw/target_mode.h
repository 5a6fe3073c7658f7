// Which soft-DTW quantity becomes the regression target (see softdtw.h and
// the "Soft-DTW targets" section of DESIGN.md).
#ifndef MOTIONEDIT_MODEL_SOFTDTW_TARGET_MODE_H_
#define MOTIONEDIT_MODEL_SOFTDTW_TARGET_MODE_H_

#include <string_view>

#include "absl/status/statusor.h"

namespace motionedit::softdtw {

enum class TargetMode {
  kRaw,         // sdtw(x, y), the paper as written
  kDivergence,  // sdtw(x, y) - (sdtw(x, x) + sdtw(y, y)) / 2
  kDebiased,    // sdtw(x, y) - sdtw(0_n, 0_m)
};

// "raw", "divergence" or "debiased" (exact, lower case); InvalidArgument
// naming the string otherwise. Thread-safe.
absl::StatusOr<TargetMode> ParseTargetMode(std::string_view name);

// The name ParseTargetMode accepts for `mode`. Thread-safe.
std::string_view TargetModeName(TargetMode mode);

}  // namespace motionedit::softdtw

#endif  // MOTIONEDIT_MODEL_SOFTDTW_TARGET_MODE_H_
