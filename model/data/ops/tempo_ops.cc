// Timing edits as operators: play faster or slower (a walk may instead keep
// its length and cover more or less ground), and shift the action earlier or
// later.
#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "model/data/ops/ops_internal.h"
#include "model/motion/resample.h"

namespace motionedit::data::ops {
namespace {

// Per-frame motion energy: summed change of every body joint's local rotation
// (radians per frame), lightly smoothed.
std::vector<double> Energy(const motion::Motion& m) {
  const int n = m.num_frames;
  std::vector<double> e(n, 0.0), s(n, 0.0);
  for (int f = 1; f < n; ++f)
    for (int j = 1; j < motion::kNumJoints; ++j)
      e[f] += motion::RotationAngleBetween(motion::AxisAngleToMatrix(m.Rotation(f, j)),
                                           motion::AxisAngleToMatrix(m.Rotation(f - 1, j)));
  if (n > 1) e[0] = e[1];
  for (int f = 0; f < n; ++f) {
    int count = 0;
    for (int g = std::max(0, f - 3); g <= std::min(n - 1, f + 3); ++g) s[f] += e[g], ++count;
    s[f] /= count;
  }
  return s;
}

}  // namespace

absl::StatusOr<OperatorResult> Tempo(const OpContext& c, bool faster, Rng& rng) {
  const char* family = faster ? "faster" : "slower";
  const double factor = faster ? rng.Uniform(1.4, 1.9) : rng.Uniform(0.5, 0.72);
  const motion::Motion window = c.Window();
  const bool moving = MeanGroundSpeed(window) > 0.4;
  // Nothing to speed up in a clip that stands still.
  if (!moving && Quantile(Energy(window), 0.9) < 0.02) return NotApplicable(family, "the source barely moves");
  OperatorResult r;
  r.source = window;
  // The same stretch of clip in fewer (more) frames; a walk may instead keep
  // its length and play more (less) of the clip in it.
  const int keep_span = static_cast<int>(std::lround(c.frames * factor));
  const bool room = c.start + keep_span <= c.clip.num_frames;
  if (c.same_length_tempo && !room && !c.loop_tempo)
    return NotApplicable(family, absl::StrFormat("the clip has no %d frames from the window's start to play at the same length",
                                                 keep_span));
  const bool keep_length = c.same_length_tempo || (moving && room && rng.Chance(0.5));
  absl::StatusOr<motion::Motion> target;
  if (keep_length) {
    // loop_tempo: where the clip ends too soon, its last cycle repeats (a walk
    // walks on); without it only windows far from the clip's end could be
    // played faster.
    absl::StatusOr<motion::Motion> span = FramesLooped(c.clip, c.start, keep_span);
    if (!span.ok())
      return NotApplicable(family, absl::StrFormat("the clip has no %d frames from the window's start to play at the "
                                                   "same length, and %s",
                                                   keep_span, span.status().message()));
    target = motion::Retime(*span, c.frames);
  } else {
    const int frames = static_cast<int>(std::lround(c.frames / factor));
    if (frames < 12) return NotApplicable(family, "the clip would last under 12 frames");
    if (frames > c.max_frames)
      return NotApplicable(family, absl::StrFormat("the slowed clip would need %d frames (max %d)", frames, c.max_frames));
    target = motion::Retime(window, frames);
  }
  if (!target.ok()) return target.status();
  r.target = *std::move(target);
  return r;
}

absl::StatusOr<OperatorResult> Shift(const OpContext& c, bool earlier, Rng& rng) {
  const char* family = earlier ? "earlier" : "later";
  const motion::Motion window = c.Window();
  const int n = window.num_frames;
  if (MeanGroundSpeed(window) > 0.25) return NotApplicable(family, "the source travels (no single action to move)");
  const std::vector<double> e = Energy(window);
  const double base = Quantile(e, 0.2), peak = Quantile(e, 0.98);
  if (peak - base < 0.03) return NotApplicable(family, "no distinct action in the source");
  const double threshold = base + 0.25 * (peak - base);
  // The longest run of frames above the threshold is the action.
  int best_a = 0, best_b = 0;
  for (int f = 0; f < n;) {
    if (e[f] <= threshold) { ++f; continue; }
    int g = f;
    while (g < n && e[g] > threshold) ++g;
    if (g - f > best_b - best_a) best_a = f, best_b = g;
    f = g;
  }
  const int room = earlier ? best_a : n - best_b;
  const int wanted = static_cast<int>(n * rng.Uniform(0.2, 0.35));
  const int shift = std::min(wanted, room - 2);
  if (shift < std::max(6, n / 7))
    return NotApplicable(family, absl::StrFormat("the action has only %d quiet frames %s it", room,
                                                 earlier ? "before" : "after"));
  OperatorResult r;
  r.source = window;
  r.target = window;
  for (int f = 0; f < n; ++f) {
    const int from = std::clamp(earlier ? f + shift : f - shift, 0, n - 1);
    for (int j = 0; j < motion::kNumJoints; ++j) r.target.SetRotation(f, j, window.Rotation(from, j));
    r.target.SetTranslation(f, window.Translation(from));
  }
  return r;
}

}  // namespace motionedit::data::ops
