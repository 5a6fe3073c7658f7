#include "model/engine/length_policy.h"

#include <algorithm>
#include <cmath>

namespace motionedit::engine {

int64_t PolicyTargetFrames(double log_ratio, int64_t source_frames, int64_t max_frames) {
  if (!std::isfinite(log_ratio) || std::abs(log_ratio) <= std::log(kLengthPolicyMinRatio)) return source_frames;
  const double frames = std::round(static_cast<double>(source_frames) * std::exp(log_ratio));
  const int64_t lo = std::min(kLengthPolicyMinFrames, source_frames);
  const int64_t hi = std::max(max_frames, lo);
  return std::clamp(static_cast<int64_t>(std::clamp(frames, 0.0, 1e9)), lo, hi);
}

}  // namespace motionedit::engine
