// Whole-body edits as operators: turn left or right (the root's heading and
// its path bent together, the planted feet kept), lean forward or stand
// straighter (spine flexion).
#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "model/data/ops/foot_lock.h"
#include "model/data/ops/ops_internal.h"

namespace motionedit::data::ops {
namespace {

using motion::Mat3;
using motion::Vec3;

constexpr double kDeg = M_PI / 180.0;

// Adds `pitch[f]` radians of forward flexion, spread over the spine, with the
// neck giving a little back so the gaze follows less than the chest.
motion::Motion Flex(const motion::Motion& m, const std::vector<double>& pitch) {
  motion::Motion out = m;
  constexpr int kJoints[] = {kSpine1, kSpine2, kSpine3, kNeck};
  constexpr double kShares[] = {0.4, 0.3, 0.3, -0.25};
  for (int f = 0; f < m.num_frames; ++f)
    for (int i = 0; i < 4; ++i) {
      const Mat3 bend = motion::RotX(kShares[i] * pitch[f]);
      out.SetRotation(f, kJoints[i], motion::MatrixToAxisAngle(bend * motion::AxisAngleToMatrix(m.Rotation(f, kJoints[i]))));
    }
  return out;
}

}  // namespace

absl::StatusOr<OperatorResult> Turn(const OpContext& c, bool left, Rng& rng) {
  const char* family = left ? "turn_left" : "turn_right";
  const PosedMotion src(c.Window(), c.skeleton);
  const int n = src.num_frames();
  if (MeanGroundSpeed(src.motion) < 0.4)
    return NotApplicable(family, "the source does not travel (a turn bends a path)");
  const double total = (left ? 1.0 : -1.0) * rng.Uniform(40, 110) * kDeg;
  const double fps = src.motion.fps;
  const int length = std::min(n - 1, static_cast<int>(std::max(fps, rng.Uniform(0.4, 0.8) * n)));
  const int start = rng.Int(std::max(1, n - length));
  PosedMotion out = src;
  Vec3 pos = src.motion.Translation(0);
  for (int f = 0; f < n; ++f) {
    const double yaw = total * Smoothstep((f - start) / static_cast<double>(length));
    const Mat3 turn = motion::RotZ(yaw);
    out.motion.SetRotation(f, kPelvis, motion::MatrixToAxisAngle(turn * src.R(f, kPelvis)));
    if (f > 0) {
      Vec3 step = src.motion.Translation(f) - src.motion.Translation(f - 1);
      const double dz = step.z;
      step.z = 0;
      pos = pos + turn * step;
      pos.z += dz;
    }
    out.motion.SetTranslation(f, pos);
  }
  out.Refresh();
  const FootContacts contacts = FindContacts(src);
  const double missed = ReachAnkleTargets(out, PlantedAnkles(out, contacts, &src));
  if (missed > 0.03)
    return NotApplicable(family, absl::StrFormat("a planted foot cannot be reached (%.0f cm short)", 100 * missed));
  OperatorResult r;
  r.source = src.motion;
  r.target = out.motion;
  return r;
}

absl::StatusOr<OperatorResult> Lean(const OpContext& c, bool forward, Rng& rng) {
  const char* family = forward ? "lean_forward" : "stand_straighter";
  const PosedMotion src(c.Window(), c.skeleton);
  const int n = src.num_frames();
  std::vector<double> pitch(n);
  for (int f = 0; f < n; ++f) pitch[f] = TrunkPitch(src, f);
  const double mean_pitch = Quantile(pitch, 0.5);
  const std::vector<double> env = DrawEnvelope(n, src.motion.fps, rng);
  OperatorResult r;
  if (!forward && mean_pitch > 15 * kDeg) {
    // Straighten what is there.
    const double share = rng.Uniform(0.6, 1.0);
    std::vector<double> d(n);
    for (int f = 0; f < n; ++f) d[f] = -env[f] * share * std::max(0.0, pitch[f] - 3 * kDeg);
    r.source = src.motion;
    r.target = Flex(src.motion, d);
    return r;
  }
  const double amount = rng.Uniform(20, 40) * kDeg;
  if (mean_pitch + amount > 75 * kDeg)
    return NotApplicable(family, absl::StrFormat("the chest already leans %.0f degrees", mean_pitch / kDeg));
  std::vector<double> d(n);
  for (int f = 0; f < n; ++f) d[f] = env[f] * amount;
  const motion::Motion leaning = Flex(src.motion, d);
  // Standing straighter from an upright source is the lean played backwards.
  r.source = forward ? src.motion : leaning;
  r.target = forward ? leaning : src.motion;
  return r;
}

}  // namespace motionedit::data::ops
