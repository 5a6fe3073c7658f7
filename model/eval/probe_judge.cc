#include "model/eval/probe_judge.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "model/data/ops/posed.h"
#include "model/motion/features.h"

namespace motionedit::eval {
namespace {

using data::ops::PosedMotion;
using motion::Vec3;
using I = ProbeIntent;

// A turn is at least kTurnDeg and at most a half circle (kMaxTurnDeg): asked to
// turn left, a walk that spins round 300 degrees has not done what was asked.
constexpr double kArmChange = 0.20, kOtherWrist = 0.15, kFaster = 1.2, kSlower = 0.83, kTurnDeg = 30, kMaxTurnDeg = 180,
                 kSquat = 0.05, kLeanDeg = 15, kStillShare = 0.5, kTravelLo = 0.8, kTravelHi = 1.25,
                 kInPlaceTravel = 0.3, kHeadingDeg = 15, kWalking = 1.0;

const std::map<std::string, I>& Names() {
  static const std::map<std::string, I>* const kNames = new std::map<std::string, I>{
      {"raise_arm", I::kRaiseArm},       {"lower_arm", I::kLowerArm},         {"wave_higher", I::kWaveHigher},
      {"faster", I::kFaster},            {"slower", I::kSlower},              {"bigger_steps", I::kBiggerSteps},
      {"smaller_steps", I::kSmallerSteps}, {"turn_left", I::kTurnLeft},        {"turn_right", I::kTurnRight},
      {"squat_deeper", I::kSquatDeeper}, {"squat_shallower", I::kSquatShallower}, {"lean_forward", I::kLeanForward},
      {"keep_arms_still", I::kKeepArmsStill},
  };
  return *kNames;
}

// What the judge measures of one motion.
struct Measures {
  double wrist[2] = {0, 0};  // 75th-percentile wrist height above the pelvis
  double travel = 0;         // ground path of the pelvis, metres
  double heading = 0;        // net heading change, degrees
  double speed = 0;          // ground speed, m/s
  double joint_speed = 0;    // summed body-joint rotation speed, rad/s
  double squat_bottom = 0;   // lowest pelvis height above the feet
  double pitch = 0;          // median chest pitch, degrees
  double arm_spread = 0;     // wrists' spread about their mean in the chest's frame
};

Measures Measure(const motion::Motion& m) {
  const PosedMotion p(m, motion::Skeleton::Default());
  const int n = m.num_frames;
  Measures out;
  for (int s = 0; s < 2; ++s) {
    std::vector<double> h(n);
    for (int f = 0; f < n; ++f) h[f] = p.P(f, data::ops::Wrist(s)).z - p.P(f, 0).z;
    out.wrist[s] = data::ops::Quantile(h, 0.75);
  }
  double prev = motion::HeadingOf(p.R(0, 0));
  std::vector<double> pitch(n), bottom(n);
  for (int f = 0; f < n; ++f) {
    if (f > 0) {
      const Vec3 a = m.Translation(f - 1), b = m.Translation(f);
      out.travel += std::hypot(b.x - a.x, b.y - a.y);
      const double h = motion::HeadingOf(p.R(f, 0));
      out.heading += std::remainder(h - prev, 2 * M_PI) * 180 / M_PI;
      prev = h;
      for (int j = 1; j < motion::kNumJoints; ++j)
        out.joint_speed += motion::RotationAngleBetween(motion::AxisAngleToMatrix(m.Rotation(f, j)),
                                                        motion::AxisAngleToMatrix(m.Rotation(f - 1, j)));
    }
    const Vec3 up = p.R(f, data::ops::kSpine3) * Vec3{0, 1, 0};
    const Vec3 fw = p.R(f, 0) * Vec3{0, 0, 1};
    const Vec3 fwd = data::ops::Normalized({fw.x, fw.y, 0});
    pitch[f] = std::atan2(up.Dot(fwd), up.z) * 180 / M_PI;
    double feet = 1e9;
    for (int j : {data::ops::kLeftFoot, data::ops::kRightFoot, data::ops::kLeftAnkle, data::ops::kRightAnkle})
      feet = std::min(feet, p.P(f, j).z);
    bottom[f] = p.P(f, 0).z - feet;
  }
  const double duration = std::max(1, n - 1) / m.fps;
  out.speed = out.travel / duration;
  out.joint_speed /= duration;
  out.squat_bottom = *std::min_element(bottom.begin(), bottom.end());
  std::nth_element(pitch.begin(), pitch.begin() + n / 2, pitch.end());
  out.pitch = pitch[n / 2];
  out.arm_spread = data::ops::ArmSpread(p);
  return out;
}

const char* SideName(int side) { return side == 0 ? "left" : "right"; }

}  // namespace

absl::StatusOr<ProbeIntent> ParseProbeIntent(const std::string& name) {
  const auto it = Names().find(name);
  if (it != Names().end()) return it->second;
  std::vector<std::string> all;
  for (const auto& [k, v] : Names()) all.push_back(k);
  return absl::InvalidArgumentError(
      absl::StrFormat("unknown probe intent '%s' (one of %s)", name, absl::StrJoin(all, ", ")));
}

const char* ProbeIntentName(ProbeIntent intent) {
  for (const auto& [k, v] : Names())
    if (v == intent) return k.c_str();
  return "?";
}

bool IntentHasSide(ProbeIntent i) { return i == I::kRaiseArm || i == I::kLowerArm || i == I::kWaveHigher; }

bool Contrasts(ProbeIntent a, int side_a, ProbeIntent b, int side_b) {
  auto up = [](I i) { return i == I::kRaiseArm || i == I::kWaveHigher; };
  if (up(a) && up(b)) return side_a != side_b;
  if ((up(a) && b == I::kLowerArm) || (a == I::kLowerArm && up(b))) return side_a == side_b;
  const std::pair<I, I> pairs[] = {{I::kFaster, I::kSlower}, {I::kBiggerSteps, I::kSmallerSteps},
                                   {I::kTurnLeft, I::kTurnRight}, {I::kSquatDeeper, I::kSquatShallower}};
  for (const auto& [x, y] : pairs)
    if ((a == x && b == y) || (a == y && b == x)) return true;
  return false;
}

absl::StatusOr<Judgement> JudgeEdit(ProbeIntent intent, int side, const motion::Motion& source,
                                    const motion::Motion& edited) {
  for (const motion::Motion* m : {&source, &edited})
    if (absl::Status s = motion::ValidateMotion(*m); !s.ok()) return s;
  if (IntentHasSide(intent) && side != 0 && side != 1)
    return absl::InvalidArgumentError(absl::StrFormat("probe intent %s needs a side", ProbeIntentName(intent)));
  const Measures s = Measure(source), e = Measure(edited);
  Judgement j;
  std::vector<std::string> parts;
  bool ok = true;
  auto need = [&](bool cond, const std::string& what) {
    parts.push_back(absl::StrFormat("%s%s", what, cond ? "" : " FAIL"));
    ok = ok && cond;
  };
  bool keep_travel = true, keep_heading = true;
  switch (intent) {
    case I::kRaiseArm: case I::kWaveHigher: case I::kLowerArm: {
      const bool up = intent != I::kLowerArm;
      j.value = e.wrist[side] - s.wrist[side];
      const double other = e.wrist[1 - side] - s.wrist[1 - side];
      need(up ? j.value >= kArmChange : j.value <= -kArmChange,
           absl::StrFormat("%s wrist %+.2f m (%s %.2f)", SideName(side), j.value, up ? ">=" : "<=", up ? kArmChange : -kArmChange));
      need(std::abs(other) <= kOtherWrist, absl::StrFormat("%s wrist %+.2f m (within %.2f)", SideName(1 - side), other, kOtherWrist));
      break;
    }
    case I::kFaster: case I::kSlower: {
      const bool walks = s.travel >= kWalking;
      j.value = walks ? e.speed / std::max(1e-9, s.speed) : e.joint_speed / std::max(1e-9, s.joint_speed);
      const bool faster = intent == I::kFaster;
      need(faster ? j.value >= kFaster : j.value <= kSlower,
           absl::StrFormat("%s x%.2f (%s %.2f)", walks ? "ground speed" : "joint speed", j.value, faster ? ">=" : "<=",
                           faster ? kFaster : kSlower));
      keep_travel = false;
      break;
    }
    case I::kBiggerSteps: case I::kSmallerSteps: {
      const bool bigger = intent == I::kBiggerSteps;
      j.value = e.travel / std::max(1e-9, s.travel);
      need(s.travel >= kWalking, absl::StrFormat("source travels %.2f m (>= %.1f to judge steps)", s.travel, kWalking));
      need(bigger ? j.value >= kFaster : j.value <= kSlower,
           absl::StrFormat("ground covered x%.2f (%s %.2f)", j.value, bigger ? ">=" : "<=", bigger ? kFaster : kSlower));
      keep_travel = false;
      break;
    }
    case I::kTurnLeft: case I::kTurnRight: {
      const bool left = intent == I::kTurnLeft;
      j.value = e.heading - s.heading;
      const double turn = left ? j.value : -j.value;
      need(turn >= kTurnDeg && turn <= kMaxTurnDeg,
           absl::StrFormat("heading %+.0f deg (%+.0f to %+.0f)", j.value, left ? kTurnDeg : -kTurnDeg,
                           left ? kMaxTurnDeg : -kMaxTurnDeg));
      keep_heading = false;
      break;
    }
    case I::kSquatDeeper: case I::kSquatShallower: {
      const bool deeper = intent == I::kSquatDeeper;
      j.value = s.squat_bottom - e.squat_bottom;  // > 0: lower
      need(deeper ? j.value >= kSquat : j.value <= -kSquat,
           absl::StrFormat("bottom %+.0f cm lower (%s %+.0f)", 100 * j.value, deeper ? ">=" : "<=",
                           100 * (deeper ? kSquat : -kSquat)));
      // A body whose pelvis ends below its feet has not squatted deeper: the
      // legs have folded through themselves.
      need(e.squat_bottom > 0, absl::StrFormat("pelvis %+.2f m above the feet at the bottom (> 0)", e.squat_bottom));
      break;
    }
    case I::kLeanForward:
      j.value = e.pitch - s.pitch;
      need(j.value >= kLeanDeg, absl::StrFormat("chest pitch %+.0f deg (>= %.0f)", j.value, kLeanDeg));
      break;
    case I::kKeepArmsStill:
      j.value = e.arm_spread / std::max(1e-9, s.arm_spread);
      need(j.value <= kStillShare, absl::StrFormat("arm motion x%.2f (<= %.2f)", j.value, kStillShare));
      break;
  }
  if (keep_travel) {
    if (s.travel >= kWalking) {
      const double r = e.travel / s.travel;
      need(r >= kTravelLo && r <= kTravelHi, absl::StrFormat("travel x%.2f (%.2f-%.2f)", r, kTravelLo, kTravelHi));
    } else {
      need(std::abs(e.travel - s.travel) <= kInPlaceTravel,
           absl::StrFormat("travel %+.2f m (within %.1f)", e.travel - s.travel, kInPlaceTravel));
    }
  }
  if (keep_heading) {
    const double dh = e.heading - s.heading;
    need(std::abs(dh) <= kHeadingDeg, absl::StrFormat("heading %+.0f deg (within %.0f)", dh, kHeadingDeg));
  }
  j.pass = ok;
  j.detail = absl::StrJoin(parts, "; ");
  return j;
}

}  // namespace motionedit::eval
