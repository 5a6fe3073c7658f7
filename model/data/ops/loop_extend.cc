// Continues a clip past its end by repeating its last cycle (FramesLooped,
// ops_internal.h): the period is the lag at which the clip's tail best
// matches itself, and each repeat is carried on by the rigid ground motion
// (yaw and offset) that the cycle itself makes.
#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"
#include "model/data/ops/ops_internal.h"
#include "model/motion/features.h"

namespace motionedit::data::ops {
namespace {

using motion::Mat3;
using motion::Vec3;

// Frames compared at the seam: matching several frames matches the velocity too.
constexpr int kSeamFrames = 5;
// Shortest and longest cycle looked for, seconds.
constexpr double kMinPeriodS = 0.4, kMaxPeriodS = 3.0;

// Mean angle, radians, between two frames' body-joint rotations and their
// root tilts (the root's rotation with its heading taken out).
double PoseDistance(const motion::Motion& m, int a, int b) {
  const Mat3 ra = motion::AxisAngleToMatrix(m.Rotation(a, 0)), rb = motion::AxisAngleToMatrix(m.Rotation(b, 0));
  double sum = motion::RotationAngleBetween(motion::RotZ(-motion::HeadingOf(ra)) * ra,
                                            motion::RotZ(-motion::HeadingOf(rb)) * rb);
  for (int j = 1; j < motion::kNumJoints; ++j)
    sum += motion::RotationAngleBetween(motion::AxisAngleToMatrix(m.Rotation(a, j)),
                                        motion::AxisAngleToMatrix(m.Rotation(b, j)));
  return sum / motion::kNumJoints;
}

}  // namespace

absl::StatusOr<motion::Motion> FramesLooped(const motion::Motion& clip, int from, int count) {
  const int n = clip.num_frames;
  if (from + count <= n) return Frames(clip, from, count);
  const int have = n - from;
  const int shortest = std::max(2, static_cast<int>(std::lround(kMinPeriodS * clip.fps)));
  const int longest = std::min(have - kSeamFrames, static_cast<int>(std::lround(kMaxPeriodS * clip.fps)));
  double best = std::numeric_limits<double>::infinity();
  int period = 0;
  for (int p = shortest; p <= longest; ++p) {
    double cost = 0;
    for (int k = 0; k < kSeamFrames; ++k) cost += PoseDistance(clip, n - 1 - k, n - 1 - k - p);
    cost /= kSeamFrames;
    if (cost < best) best = cost, period = p;
  }
  if (period == 0 || best > kLoopTolerance)
    return absl::FailedPreconditionError(absl::StrFormat(
        "the clip's last %d frames repeat no cycle of %.1f-%.1f s (closest %.3f rad per joint, at most %.3f)", have,
        kMinPeriodS, kMaxPeriodS, best, kLoopTolerance));
  // The rigid ground motion of one cycle: frame a's placement onto frame b's.
  const int a = n - 1 - period, b = n - 1;
  const double yaw = motion::HeadingOf(motion::AxisAngleToMatrix(clip.Rotation(b, 0))) -
                     motion::HeadingOf(motion::AxisAngleToMatrix(clip.Rotation(a, 0)));
  const Mat3 turn = motion::RotZ(yaw);
  const Vec3 ta = clip.Translation(a), tb = clip.Translation(b);
  // The clip's own frames, then each new frame is the one a cycle back (in
  // `out` already: period <= have - kSeamFrames) carried on by the cycle.
  motion::Motion out = motion::Motion::Zeros(count, clip.fps);
  const motion::Motion tail = Frames(clip, from, have);
  std::copy(tail.poses.begin(), tail.poses.end(), out.poses.begin());
  std::copy(tail.trans.begin(), tail.trans.end(), out.trans.begin());
  for (int f = have; f < count; ++f) {
    const int s = f - period;
    for (int j = 1; j < motion::kNumJoints; ++j) out.SetRotation(f, j, out.Rotation(s, j));
    out.SetRotation(f, 0, motion::MatrixToAxisAngle(turn * motion::AxisAngleToMatrix(out.Rotation(s, 0))));
    const Vec3 t = out.Translation(s);
    const Vec3 ground = turn * Vec3{t.x - ta.x, t.y - ta.y, 0};
    out.SetTranslation(f, {ground.x + tb.x, ground.y + tb.y, t.z});
  }
  return out;
}

}  // namespace motionedit::data::ops
