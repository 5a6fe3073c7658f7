// Leg edits as operators: longer or shorter steps, a deeper or shallower
// squat, a higher jump, a higher kick — each with the planted feet kept where
// they stand (foot_lock.h).
#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "model/data/ops/foot_lock.h"
#include "model/data/ops/ops_internal.h"

namespace motionedit::data::ops {
namespace {

using motion::Quat;
using motion::Vec3;

constexpr double kDeg = M_PI / 180.0;
constexpr double kMaxSlide = 0.03;  // metres a planted foot may move after the clean-up

// Scales a joint's rotation about its clip average by `scale`.
void ScaleAboutMean(motion::Motion& m, int joint, double scale) {
  const Quat mean = MeanRotation(m, joint, 0, m.num_frames);
  for (int f = 0; f < m.num_frames; ++f) {
    const Quat rel = motion::QuatMul(QuatConj(mean), motion::AxisAngleToQuat(m.Rotation(f, joint)));
    m.SetRotation(f, joint, motion::QuatToAxisAngle(motion::QuatMul(mean, QuatPow(rel, scale))));
  }
}

// Keeps the source's planted feet planted in `out` (same timing as `src`).
absl::Status Replant(const char* family, const PosedMotion& src, PosedMotion& out, bool source_heights) {
  const FootContacts contacts = FindContacts(src);
  const AnkleTargets targets = PlantedAnkles(out, contacts, source_heights ? &src : nullptr);
  const double missed = ReachAnkleTargets(out, targets);
  if (missed > 0.03)
    return NotApplicable(family, absl::StrFormat("a planted foot cannot be reached (%.0f cm short)", 100 * missed));
  const double slide = MaxPlantedSlide(out, contacts);
  if (slide > kMaxSlide)
    return NotApplicable(family, absl::StrFormat("a planted foot would slide %.0f cm", 100 * slide));
  return absl::OkStatus();
}

OperatorResult LegEdit(const PosedMotion& src, const PosedMotion& out, int side = -1) {
  OperatorResult r;
  r.source = src.motion;
  r.target = out.motion;
  r.side = side;
  r.limb = "leg";
  return r;
}

std::vector<double> PelvisHeights(const PosedMotion& m) {
  std::vector<double> z(m.num_frames());
  for (int f = 0; f < m.num_frames(); ++f) z[f] = m.P(f, kPelvis).z;
  return z;
}

}  // namespace

absl::StatusOr<OperatorResult> Steps(const OpContext& c, bool bigger, Rng& rng) {
  const char* family = bigger ? "bigger_steps" : "smaller_steps";
  const PosedMotion src(c.Window(), c.skeleton);
  const double speed = MeanGroundSpeed(src.motion);
  const FootContacts contacts = FindContacts(src);
  int runs[2] = {0, 0};
  for (int s = 0; s < 2; ++s)
    for (int f = 0; f < src.num_frames(); ++f) runs[s] += contacts[s][f] && (f == 0 || !contacts[s][f - 1]);
  if (speed < 0.4 || runs[0] < 1 || runs[1] < 1)
    return NotApplicable(family, absl::StrFormat("the source does not walk (%.2f m/s, %d and %d foot plants)", speed,
                                                 runs[0], runs[1]));
  const double scale = bigger ? rng.Uniform(1.3, 1.6) : rng.Uniform(0.55, 0.75);
  PosedMotion out = src;
  for (int side = 0; side < 2; ++side) {
    ScaleAboutMean(out.motion, Hip(side), scale);
    ScaleAboutMean(out.motion, Knee(side), 1 + 0.5 * (scale - 1));
  }
  // The pelvis covers the ground at the steps' new length.
  const Vec3 t0 = src.motion.Translation(0);
  for (int f = 0; f < out.num_frames(); ++f) {
    const Vec3 t = src.motion.Translation(f);
    out.motion.SetTranslation(f, {t0.x + scale * (t.x - t0.x), t0.y + scale * (t.y - t0.y), t.z});
  }
  out.Refresh();
  if (absl::Status s = Replant(family, src, out, /*source_heights=*/true); !s.ok()) return s;
  // A longer swing must not scuff through the floor: a swinging ankle goes no
  // lower than the source's did at that moment.
  AnkleTargets lift;
  for (int s = 0; s < 2; ++s) {
    lift.active[s].assign(out.num_frames(), 0);
    lift.position[s].assign(out.num_frames(), Vec3{});
    for (int f = 0; f < out.num_frames(); ++f) {
      const Vec3 p = out.P(f, Ankle(s));
      const double z = src.P(f, Ankle(s)).z;
      if (contacts[s][f] || p.z >= z) continue;
      lift.active[s][f] = 1;
      lift.position[s][f] = {p.x, p.y, z};
    }
  }
  ReachAnkleTargets(out, lift, /*blend=*/0);
  return LegEdit(src, out);
}

absl::StatusOr<OperatorResult> Squat(const OpContext& c, bool deeper, Rng& rng) {
  const char* family = deeper ? "squat_deeper" : "squat_shallower";
  const PosedMotion src(c.Window(), c.skeleton);
  const int n = src.num_frames();
  const std::vector<double> z = PelvisHeights(src);
  const double standing = Quantile(z, 0.95);
  const double depth = standing - *std::min_element(z.begin(), z.end());
  if (depth < 0.12 || MeanGroundSpeed(src.motion) > 0.25)
    return NotApplicable(family, absl::StrFormat("no squat in the source (the pelvis drops %.2f m)", depth));
  if (ContactShare(FindContacts(src)) < 0.8) return NotApplicable(family, "the feet are not planted through the squat");
  // The drop below standing is scaled; at least 6 cm more or less at the bottom.
  double k = deeper ? rng.Uniform(1.35, 1.8) : rng.Uniform(0.35, 0.65);
  if (deeper) k = std::max(k, 1 + 0.06 / depth);
  else k = std::min(k, 1 - 0.06 / depth);
  if (k > 2.2 || k < 0.1) return NotApplicable(family, "the squat is too shallow to change by 6 cm");
  PosedMotion out = src;
  const double heading_back = 0.3;  // the hips go back as they go down
  for (int f = 0; f < n; ++f) {
    const double extra = (k - 1) * std::max(0.0, standing - z[f]);  // > 0: further down
    const Vec3 fwd3 = src.R(f, kPelvis) * Vec3{0, 0, 1};
    const Vec3 fwd = Normalized({fwd3.x, fwd3.y, 0});
    const Vec3 t = src.motion.Translation(f);
    out.motion.SetTranslation(f, t - Vec3{0, 0, extra} - fwd * (heading_back * extra));
    // The chest leans forward a little more the lower the hips (balance).
    const motion::Mat3 lean = motion::RotX(0.9 * extra);
    out.motion.SetRotation(f, kSpine1, motion::MatrixToAxisAngle(lean * motion::AxisAngleToMatrix(src.motion.Rotation(f, kSpine1))));
  }
  out.Refresh();
  // Feet where the source had them, frame by frame; the legs fold by IK.
  AnkleTargets targets;
  for (int s = 0; s < 2; ++s) {
    targets.active[s].assign(n, 1);
    targets.position[s].resize(n);
    for (int f = 0; f < n; ++f) targets.position[s][f] = src.P(f, Ankle(s));
  }
  const double missed = ReachAnkleTargets(out, targets);
  if (missed > 0.03)
    return NotApplicable(family, absl::StrFormat("the feet cannot stay planted (%.0f cm short)", 100 * missed));
  const std::vector<double> z2 = PelvisHeights(out);
  const double change = *std::min_element(z.begin(), z.end()) - *std::min_element(z2.begin(), z2.end());
  if ((deeper && change < 0.05) || (!deeper && change > -0.05))
    return NotApplicable(family, absl::StrFormat("the bottom would move only %.0f cm", 100 * std::abs(change)));
  return LegEdit(src, out);
}

absl::StatusOr<OperatorResult> JumpHigher(const OpContext& c, Rng& rng) {
  const PosedMotion src(c.Window(), c.skeleton);
  const int n = src.num_frames();
  const double floor = FloorHeight(src);
  // Flight: both feet off the floor.
  std::vector<uint8_t> flight(n);
  for (int f = 0; f < n; ++f)
    flight[f] = std::min(src.P(f, kLeftFoot).z, src.P(f, kRightFoot).z) > floor + 0.06;
  const double k = rng.Uniform(1.7, 2.4);
  const double tuck = rng.Uniform(25, 45) * kDeg;
  PosedMotion out = src;
  double best = 0;
  for (int f = 0; f < n;) {
    if (!flight[f]) { ++f; continue; }
    int g = f;
    while (g < n && flight[g]) ++g;
    if (g - f >= 3 && f > 0 && g < n) {
      const double z0 = src.P(f - 1, kPelvis).z, z1 = src.P(g, kPelvis).z;
      for (int h = f; h < g; ++h) {
        const double line = z0 + (z1 - z0) * (h - f + 1.0) / (g - f + 1.0);
        const double rise = src.P(h, kPelvis).z - line;
        best = std::max(best, rise);
        Vec3 t = out.motion.Translation(h);
        t.z += (k - 1) * std::max(0.0, rise);
        out.motion.SetTranslation(h, t);
      }
      // A higher jump tucks the legs more at the top of its flight.
      double top = 1e-6;
      for (int h = f; h < g; ++h) top = std::max(top, src.P(h, kPelvis).z - z0 - (z1 - z0) * (h - f + 1.0) / (g - f + 1.0));
      for (int h = f; h < g; ++h) {
        const double line = z0 + (z1 - z0) * (h - f + 1.0) / (g - f + 1.0);
        const double e = Smoothstep((src.P(h, kPelvis).z - line) / top) * tuck;
        for (int s = 0; s < 2; ++s) {
          out.motion.SetRotation(h, Knee(s), motion::MatrixToAxisAngle(motion::RotX(e) * motion::AxisAngleToMatrix(src.motion.Rotation(h, Knee(s)))));
          out.motion.SetRotation(h, Hip(s), motion::MatrixToAxisAngle(motion::RotX(-0.6 * e) * motion::AxisAngleToMatrix(src.motion.Rotation(h, Hip(s)))));
        }
      }
    }
    f = g;
  }
  if ((k - 1) * best < 0.05)
    return NotApplicable("jump_higher", absl::StrFormat("no flight phase to raise (apex %.2f m)", best));
  return LegEdit(src, out);
}

absl::StatusOr<OperatorResult> KickHigher(const OpContext& c, Rng& rng) {
  const PosedMotion src(c.Window(), c.skeleton);
  const int n = src.num_frames();
  const double floor = FloorHeight(src);
  double peak[2] = {0, 0};
  for (int f = 0; f < n; ++f)
    for (int s = 0; s < 2; ++s) peak[s] = std::max(peak[s], src.P(f, Ankle(s)).z - floor);
  const int side = peak[0] > peak[1] ? 0 : 1;
  const FootContacts contacts = FindContacts(src);
  int planted = 0;
  for (int f = 0; f < n; ++f) planted += contacts[1 - side][f];
  if (peak[side] < 0.3 || planted < 0.7 * n || MeanGroundSpeed(src.motion) > 0.3)
    return NotApplicable("kick_higher", absl::StrFormat("no kick (the foot rises %.2f m)", peak[side]));
  const double amount = rng.Uniform(20, 35) * kDeg;
  PosedMotion out = src;
  for (int f = 0; f < n; ++f) {
    const double e = Smoothstep((src.P(f, Ankle(side)).z - floor - 0.12) / (peak[side] - 0.12));
    if (e < 1e-4) continue;
    const Vec3 up = src.R(f, kPelvis) * Vec3{0, 1, 0};
    const Vec3 d = Normalized(src.P(f, Knee(side)) - src.P(f, Hip(side)));
    const double room = std::max(0.0, AngleBetween(d, up) - 15 * kDeg);
    RotateJointInWorld(out.motion, src.frames[f], f, Hip(side), AxisRotation(d.Cross(up), e * std::min(amount, room)));
  }
  out.Refresh();
  double peak_after = 0;
  for (int f = 0; f < n; ++f) peak_after = std::max(peak_after, out.P(f, Ankle(side)).z - floor);
  if (peak_after - peak[side] < 0.08)
    return NotApplicable("kick_higher", absl::StrFormat("the foot would rise only %.2f m more", peak_after - peak[side]));
  return LegEdit(src, out, side);
}

}  // namespace motionedit::data::ops
