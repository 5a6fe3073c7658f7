#include "model/softdtw/target_mode.h"

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace motionedit::softdtw {

absl::StatusOr<TargetMode> ParseTargetMode(std::string_view name) {
  if (name == "raw") return TargetMode::kRaw;
  if (name == "divergence") return TargetMode::kDivergence;
  if (name == "debiased") return TargetMode::kDebiased;
  return absl::InvalidArgumentError(absl::StrFormat(
      "unknown soft-DTW target mode \"%s\" (expected raw, divergence or "
      "debiased)",
      name));
}

std::string_view TargetModeName(TargetMode mode) {
  switch (mode) {
    case TargetMode::kRaw:
      return "raw";
    case TargetMode::kDivergence:
      return "divergence";
    case TargetMode::kDebiased:
      return "debiased";
  }
  return "unknown";
}

}  // namespace motionedit::softdtw
