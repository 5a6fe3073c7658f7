#include "model/eval/embedder.h"

#include <cmath>

#include "model/eval/eval_joints.h"

namespace motionedit::eval {

int KinematicDctEmbedder::dims() const { return motion::kNumJoints * 3 * kCoefficients + 1; }

absl::StatusOr<std::vector<float>> KinematicDctEmbedder::Embed(const motion::Features& features, double fps) const {
  auto joints = ComputeEvalJoints(features);
  if (!joints.ok()) return joints.status();
  const int n = joints->num_frames;
  constexpr int kChannels = motion::kNumJoints * 3;
  // Linear resampling of every channel to kFrames frames.
  std::vector<double> series(static_cast<size_t>(kFrames) * kChannels);
  for (int f = 0; f < kFrames; ++f) {
    const double pos = n == 1 ? 0.0 : static_cast<double>(f) * (n - 1) / (kFrames - 1);
    const int i0 = static_cast<int>(std::floor(pos));
    const int i1 = std::min(i0 + 1, n - 1);
    const double w = pos - i0;
    for (int c = 0; c < kChannels; ++c)
      series[static_cast<size_t>(f) * kChannels + c] =
          (1 - w) * joints->At(i0, 0)[c] + w * joints->At(i1, 0)[c];  // the local points 0..21
  }
  std::vector<float> out;
  out.reserve(dims());
  for (int c = 0; c < kChannels; ++c) {
    for (int k = 0; k < kCoefficients; ++k) {
      // Orthonormal DCT-II coefficient k.
      double s = 0;
      for (int f = 0; f < kFrames; ++f)
        s += series[static_cast<size_t>(f) * kChannels + c] * std::cos(M_PI * (f + 0.5) * k / kFrames);
      s *= std::sqrt((k == 0 ? 1.0 : 2.0) / kFrames);
      out.push_back(static_cast<float>(s));
    }
  }
  out.push_back(static_cast<float>(std::log(n / fps)));
  return out;
}

}  // namespace motionedit::eval
