// Arm edits as operators: raise or lower one arm, spread both arms wider,
// hold the arms still, and hand the action over to the other limb.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "absl/strings/str_format.h"
#include "model/data/ops/ops_internal.h"

namespace motionedit::data::ops {
namespace {

using motion::Mat3;
using motion::Vec3;

constexpr double kDeg = M_PI / 180.0;
constexpr double kMaxElevation = 172 * kDeg;

// Rotates the upper arm at every frame by `delta[f]` radians of elevation
// (positive = up), in the arm's own vertical plane; near the vertical, where
// that plane is undefined, towards the side and a little forward.
void Elevate(PosedMotion& m, int side, const std::vector<double>& delta) {
  const double lateral_sign = side == 0 ? 1.0 : -1.0;
  for (int f = 0; f < m.num_frames(); ++f) {
    if (std::abs(delta[f]) < 1e-6) continue;
    const Mat3& torso = m.R(f, kSpine3);
    const Vec3 up = torso * Vec3{0, 1, 0};
    const Vec3 out = Normalized(torso * Vec3{0.8 * lateral_sign, 0, 0.6});
    const Vec3 d = Normalized(m.P(f, Elbow(side)) - m.P(f, Shoulder(side)));
    Vec3 axis = d.Cross(up);
    const Vec3 fallback = d.Cross(out);
    const double w = std::clamp(axis.Norm() / 0.35, 0.0, 1.0);  // how well defined the vertical plane is
    axis = Normalized(Normalized(axis) * w + Normalized(fallback) * (1 - w) * (delta[f] > 0 ? 1.0 : -1.0));
    if (axis.Norm() < 0.5) continue;
    RotateJointInWorld(m.motion, m.frames[f], f, Shoulder(side), AxisRotation(axis, delta[f]));
  }
  m.Refresh();
}

// Straightens (t < 1) or keeps the elbow: its rotation's angle scaled by t.
void ScaleElbow(motion::Motion& m, int side, const std::vector<double>& t) {
  for (int f = 0; f < m.num_frames; ++f) m.SetRotation(f, Elbow(side), m.Rotation(f, Elbow(side)) * t[f]);
}

absl::StatusOr<motion::Motion> RaiseArm(const PosedMotion& src, int side, const std::vector<double>& env, Rng& rng,
                                        const char* family) {
  const int n = src.num_frames();
  const double amount = rng.Uniform(60, 110) * kDeg;
  std::vector<double> elev(n), delta(n), elbow(n);
  for (int f = 0; f < n; ++f) elev[f] = ArmElevation(src, f, side);
  if (Quantile(elev, 0.75) > 125 * kDeg)
    return NotApplicable(family, absl::StrFormat("the %s arm is already raised %.0f degrees",
                                                 side == 0 ? "left" : "right", Quantile(elev, 0.75) / kDeg));
  const double straighten = rng.Uniform(0.3, 0.8);
  for (int f = 0; f < n; ++f) {
    delta[f] = env[f] * std::min(amount, kMaxElevation - elev[f]);
    elbow[f] = 1.0 - env[f] * straighten;
  }
  PosedMotion out = src;
  ScaleElbow(out.motion, side, elbow);
  out.Refresh();
  Elevate(out, side, delta);
  return out.motion;
}

// Whether an arm is up: its elevation's 75th percentile above 60 degrees.
bool ArmIsUp(const PosedMotion& m, int side) {
  std::vector<double> elev(m.num_frames());
  for (int f = 0; f < m.num_frames(); ++f) elev[f] = ArmElevation(m, f, side);
  return Quantile(elev, 0.75) > 60 * kDeg;
}

// How an arm is lowered: towards `floor` radians of elevation by `share`
// of the way, both within the envelope. With `to_hang` (OperatorInput::
// lower_to_hang) the elbow is straightened by `straighten` of its bend too,
// since a lowered arm hangs; without it the elbow keeps its bend.
struct Lowering {
  double floor = 0, share = 0, straighten = 0;
  bool to_hang = false;
  static Lowering Draw(Rng& rng, bool to_hang) {
    Lowering l;
    l.floor = rng.Uniform(8, 25) * kDeg;
    l.share = rng.Uniform(0.75, 1.0);
    l.to_hang = to_hang;
    if (to_hang) l.straighten = rng.Uniform(0.6, 0.95);
    return l;
  }
};

void LowerArm(PosedMotion& m, int side, const std::vector<double>& env, const Lowering& l) {
  std::vector<double> delta(m.num_frames()), elbow(m.num_frames());
  for (int f = 0; f < m.num_frames(); ++f) {
    delta[f] = -env[f] * l.share * std::max(0.0, ArmElevation(m, f, side) - l.floor);
    elbow[f] = 1.0 - env[f] * l.straighten;
  }
  ScaleElbow(m.motion, side, elbow);
  m.Refresh();
  Elevate(m, side, delta);
}

// The arm lowered where it is, or nullopt where it is raised first instead
// (its lowering is then that raise undone): it is lowered in place when it is
// up, or (to_hang) when its upper arm hangs but a bent elbow holds the hand
// 0.15 m above where the lowering puts it (a gesture at chest height, a jog's
// carriage).
std::optional<PosedMotion> LoweredInPlace(const PosedMotion& src, int side, const std::vector<double>& env,
                                          const Lowering& l) {
  const bool up = ArmIsUp(src, side);
  if (!up && !l.to_hang) return std::nullopt;
  PosedMotion out = src;
  LowerArm(out, side, env, l);
  if (!up && WristRise(out, src, side) < 0.15) return std::nullopt;
  return out;
}

// A user calls an arm edit done when the wrist moves a good deal (0.2 m at
// the 75th percentile of its height in the probes): the operator's edits
// must move it 0.15 m. `what` names the wrist in the refusal.
absl::Status CheckWristMoves(const OperatorResult& r, bool raise, const motion::Skeleton& skeleton,
                             const char* family, const std::string& what) {
  const PosedMotion s(r.source, skeleton), t(r.target, skeleton);
  const double rise = raise ? WristRise(s, t, r.side) : WristRise(t, s, r.side);
  if (rise < 0.15) return NotApplicable(family, absl::StrFormat("%s would move only %.2f m", what, rise));
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<OperatorResult> RaiseOrLowerArm(const OpContext& c, bool raise, Rng& rng) {
  const char* family = raise ? "raise_arm" : "lower_arm";
  const int side = rng.Int(2);
  const PosedMotion src(c.Window(), c.skeleton);
  const std::vector<double> env = DrawEnvelope(src.num_frames(), src.motion.fps, rng);
  OperatorResult r;
  r.side = side;
  r.limb = "arm";
  if (!raise && (c.lower_to_hang || ArmIsUp(src, side))) {
    const Lowering lowering = Lowering::Draw(rng, c.lower_to_hang);
    if (std::optional<PosedMotion> out = LoweredInPlace(src, side, env, lowering)) {
      r.source = src.motion;
      r.target = std::move(out->motion);
      if (absl::Status s = CheckWristMoves(r, false, c.skeleton, family, "the wrist"); !s.ok()) return s;
      return r;
    }
  }
  // A raise; a lowering of an arm that already hangs is the raise played
  // backwards (the raised arm is the source, the clip as it is the target).
  auto raised = RaiseArm(src, side, env, rng, family);
  if (!raised.ok()) return raised.status();
  r.source = raise ? src.motion : *raised;
  r.target = raise ? *std::move(raised) : src.motion;
  if (absl::Status s = CheckWristMoves(r, raise, c.skeleton, family, "the wrist"); !s.ok()) return s;
  return r;
}

absl::StatusOr<std::array<OperatorResult, 2>> RaiseOrLowerArmPair(const OpContext& c, bool raise, Rng& rng) {
  const char* family = raise ? "raise_arm" : "lower_arm";
  const PosedMotion src(c.Window(), c.skeleton);
  const int n = src.num_frames();
  const std::vector<double> env = DrawEnvelope(n, src.motion.fps, rng);
  // Each side's raise from the same draws: a copy of the generator per side.
  const Rng draws = rng;
  rng.Next();
  auto raise_side = [&](const PosedMotion& from, int side) {
    Rng r = draws;
    return RaiseArm(from, side, env, r, family);
  };
  auto copy_arm = [n](const motion::Motion& from, motion::Motion& to, int side) {
    for (int f = 0; f < n; ++f)
      for (int j : {Shoulder(side), Elbow(side)}) to.SetRotation(f, j, from.Rotation(f, j));
  };
  std::array<OperatorResult, 2> out;
  if (raise) {
    for (int side = 0; side < 2; ++side) {
      auto raised = raise_side(src, side);
      if (!raised.ok()) return raised.status();
      out[side].source = src.motion;
      out[side].target = *std::move(raised);
    }
  } else {
    // The pair's source has both arms up (or, with lower_to_hang, bent): an
    // arm that hangs in the clip (with lower_to_hang: hangs straight) is
    // raised first (its lowering is that raise undone), any other is lowered
    // where it is.
    const Lowering lowering = Lowering::Draw(rng, c.lower_to_hang);
    bool in_place[2];
    motion::Motion both = src.motion;
    for (int side = 0; side < 2; ++side) {
      in_place[side] = LoweredInPlace(src, side, env, lowering).has_value();
      if (in_place[side]) continue;
      auto raised = raise_side(src, side);
      if (!raised.ok()) return raised.status();
      copy_arm(*raised, both, side);
    }
    const PosedMotion source(both, c.skeleton);
    for (int side = 0; side < 2; ++side) {
      PosedMotion target = source;
      if (!in_place[side]) {
        copy_arm(src.motion, target.motion, side);
      } else {
        LowerArm(target, side, env, lowering);
      }
      out[side].source = source.motion;
      out[side].target = std::move(target.motion);
    }
  }
  for (int side = 0; side < 2; ++side) {
    out[side].side = side;
    out[side].limb = "arm";
    if (absl::Status s =
            CheckWristMoves(out[side], raise, c.skeleton, family, side == 0 ? "the left wrist" : "the right wrist");
        !s.ok())
      return s;
  }
  return out;
}

absl::StatusOr<OperatorResult> ArmsWider(const OpContext& c, Rng& rng) {
  PosedMotion m(c.Window(), c.skeleton);
  const int n = m.num_frames();
  const std::vector<double> env = DrawEnvelope(n, m.motion.fps, rng);
  const double amount = rng.Uniform(25, 50) * kDeg;
  OperatorResult r;
  r.source = m.motion;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    for (int f = 0; f < n; ++f) {
      const Mat3& torso = m.R(f, kSpine3);
      const Vec3 lateral = torso * Vec3{sign, 0, 0};
      const Vec3 d = Normalized(m.P(f, Elbow(side)) - m.P(f, Shoulder(side)));
      // Towards the side, never past it (an arm already straight out to the
      // side stays there).
      const double room = std::max(0.0, AngleBetween(d, lateral) - 5 * kDeg);
      const double a = env[f] * std::min(amount, room);
      if (a < 1e-4) continue;
      RotateJointInWorld(m.motion, m.frames[f], f, Shoulder(side), AxisRotation(d.Cross(lateral), a));
    }
    m.Refresh();
  }
  r.target = m.motion;
  // The wrists must end up clearly further apart.
  const PosedMotion s(r.source, c.skeleton);
  double wider = 0;
  for (int f = 0; f < n; ++f)
    wider += ((m.P(f, kLeftWrist) - m.P(f, kRightWrist)).Norm() - (s.P(f, kLeftWrist) - s.P(f, kRightWrist)).Norm()) / n;
  if (wider < 0.12) return NotApplicable("arms_wider", absl::StrFormat("the wrists would part by only %.2f m", wider));
  return r;
}

absl::StatusOr<OperatorResult> KeepArmsStill(const OpContext& c, Rng& rng) {
  const PosedMotion src(c.Window(), c.skeleton);
  const int n = src.num_frames();
  const double spread = ArmSpread(src);
  if (spread < 0.06)
    return NotApplicable("keep_arms_still", absl::StrFormat("the arms barely move (%.2f m)", spread));
  PosedMotion out = src;
  for (int j : {kLeftCollar, kRightCollar, kLeftShoulder, kRightShoulder, kLeftElbow, kRightElbow, kLeftWrist,
                kRightWrist}) {
    const motion::Vec3 held = motion::QuatToAxisAngle(MeanRotation(src.motion, j, 0, n));
    for (int f = 0; f < n; ++f) out.motion.SetRotation(f, j, held);
  }
  out.Refresh();
  // Held arms hang: lower an arm whose average carriage is raised.
  const double hang = rng.Uniform(8, 20) * kDeg;
  for (int side = 0; side < 2; ++side) {
    std::vector<double> delta(n);
    for (int f = 0; f < n; ++f) delta[f] = -std::max(0.0, ArmElevation(out, f, side) - hang - 15 * kDeg);
    Elevate(out, side, delta);
  }
  OperatorResult r;
  r.source = src.motion;
  r.target = out.motion;
  return r;
}

absl::StatusOr<OperatorResult> OtherSide(const OpContext& c, Rng& rng) {
  const PosedMotion src(c.Window(), c.skeleton);
  const int n = src.num_frames();
  // Motion energy of each limb's end, relative to the body.
  double arm[2] = {0, 0}, leg[2] = {0, 0};
  for (int f = 1; f < n; ++f)
    for (int s = 0; s < 2; ++s) {
      auto rel = [&](int g, int joint, int base) { return src.P(g, joint) - src.P(g, base); };
      arm[s] += (rel(f, Wrist(s), kSpine3) - rel(f - 1, Wrist(s), kSpine3)).Norm();
      leg[s] += (rel(f, Ankle(s), kPelvis) - rel(f - 1, Ankle(s), kPelvis)).Norm();
    }
  const double arm_ratio = std::max(arm[0], arm[1]) / std::max(1e-6, std::min(arm[0], arm[1]));
  const double leg_ratio = std::max(leg[0], leg[1]) / std::max(1e-6, std::min(leg[0], leg[1]));
  const bool use_leg = leg_ratio > arm_ratio && std::max(leg[0], leg[1]) > 0.5;
  const double ratio = use_leg ? leg_ratio : arm_ratio;
  const double* energy = use_leg ? leg : arm;
  if (ratio < 1.8 || std::max(energy[0], energy[1]) < 0.5)
    return NotApplicable("other_side", absl::StrFormat("no one-sided action (left/right %s motion %.2f / %.2f m)",
                                                       use_leg ? "leg" : "arm", energy[0], energy[1]));
  const int active = energy[0] > energy[1] ? 0 : 1;
  OperatorResult r;
  r.source = src.motion;
  if (use_leg) {
    r.target = MirrorMotion(src.motion);  // a kick moves the whole body
  } else {
    r.target = src.motion;
    MirrorLimbs(r.target, /*arms=*/true);
  }
  r.side = 1 - active;
  r.limb = use_leg ? "leg" : "arm";
  (void)rng;
  return r;
}

}  // namespace motionedit::data::ops
