#include "model/data/actions.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "absl/strings/str_format.h"
#include "model/motion/kinematics.h"

namespace motionedit::data {
namespace {

using motion::Mat3;
using motion::RotX;
using motion::RotY;
using motion::RotZ;
using motion::Vec3;
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;

double Clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }
double SmoothStep(double x) {
  x = Clamp01(x);
  return x * x * (3 - 2 * x);
}
double Lerp(double a, double b, double t) { return a + (b - a) * t; }
// 0 before `start`, rises over `ramp`, 1 inside, falls over `ramp` after start+len
// (all as fractions of the clip).
double Window(double u, double start, double len, double ramp) {
  return SmoothStep((u - start) / ramp) * (1.0 - SmoothStep((u - start - len) / ramp));
}

// What one frame of an action asks for beyond the joint rotations.
struct RootIntent {
  double heading = 0;       // absolute heading (rad)
  double forward_speed = 0; // m/s along the heading
  double left_speed = 0;    // m/s to the body's left
  double air = 0;           // metres above foot contact
};

class ActionProgram {
 public:
  ActionProgram(const ActionParams& p, const Style& s) : p_(p), s_(s), d_(DurationOf(p)) {}

  void Eval(double t, BodyPose* pose, RootIntent* root) const {
    const double u = t / d_;
    root->heading = p_.heading + p_.turn * SmoothStep(u);
    // Defaults: relaxed stance.
    for (Side side : {Side::kLeft, Side::kRight}) {
      pose->SetArm(side, s_.arm_hang + p_.arm_spread, 0, s_.elbow_rest);
      pose->SetLeg(side, 0, s_.stance_width, 0.04, 0);
    }
    pose->swing_twist_mix = s_.swing_twist_mix;
    pose->arm_twist = s_.arm_twist;
    pose->spine_share = s_.spine_share;
    pose->SetSpine(s_.posture + p_.lean);
    pose->SetHead(0);
    switch (p_.action) {
      case Action::kWalk: Gait(t, /*jog=*/false, pose, root); break;
      case Action::kJog: Gait(t, /*jog=*/true, pose, root); break;
      case Action::kStand: Stand(t, u, pose); break;
      case Action::kWave: Wave(t, u, pose); break;
      case Action::kRaiseArms: RaiseArms(u, pose); break;
      case Action::kSquat: Squat(t, pose); break;
      case Action::kJump: Jump(t, pose, root); break;
      case Action::kKick: Kick(u, pose); break;
      case Action::kPunch: Punch(t, pose); break;
      case Action::kTurnInPlace: TurnInPlace(t, u, pose); break;
      case Action::kSideStep: SideStep(t, pose, root); break;
      case Action::kBow: Bow(u, pose); break;
      case Action::kArmCircles: ArmCircles(t, pose); break;
    }
  }

 private:
  double ArmRest() const { return s_.arm_hang + p_.arm_spread; }

  void Gait(double t, bool jog, BodyPose* pose, RootIntent* root) const {
    const double phi = kTwoPi * 0.5 * p_.tempo * t;  // one gait cycle = two steps
    const double hip_amp = std::atan(p_.step_length / 1.8) * (jog ? 1.05 : 1.1) * s_.hip_swing;
    const double knee_swing = (jog ? 1.25 : 1.0) * s_.knee_swing;
    for (Side side : {Side::kLeft, Side::kRight}) {
      const double ph = side == Side::kLeft ? phi : phi + kPi;
      const double swing = std::max(0.0, std::cos(ph));
      pose->SetLeg(side, hip_amp * std::sin(ph) + (jog ? 0.15 : 0.0), 0.03,
                   (jog ? 0.3 : 0.08) + knee_swing * swing * swing,
                   0.15 * std::sin(ph + 0.6));
      // An arm held up (arm_raise, eased in over the first tenth of the
      // clip) rises to the side and forward and swings less.
      const double held = side == p_.raise_side ? p_.arm_raise * SmoothStep(t / (0.1 * d_)) : 0.0;
      const double calm = 1.0 - 0.6 * Clamp01(held / 1.2);
      const double arm = -p_.arm_swing * (jog ? 1.1 : 0.9) * hip_amp * std::sin(ph) * calm + 0.4 * held;
      const double elbow = jog ? 1.3 + 0.2 * p_.arm_swing * std::sin(ph)
                               : s_.elbow_rest + 0.15 * p_.arm_swing * (1 + std::sin(-ph));
      pose->SetArm(side, ArmRest() + (jog ? 0.1 : 0.0) + held, arm, elbow * (1.0 - 0.5 * Clamp01(held)));
    }
    pose->SetSpine(s_.posture + p_.lean + (jog ? 0.12 : 0.0), 0, 0.08 * s_.bounce * std::sin(phi));
    pose->yaw = -0.06 * s_.bounce * std::sin(phi);
    pose->roll = 0.025 * s_.bounce * std::sin(2 * phi);
    root->forward_speed = p_.step_length * p_.tempo * (1.0 + s_.step_surge * std::cos(2 * phi));
    if (jog) root->air = 0.035 * s_.bounce * std::max(0.0, -std::cos(2 * phi));
  }

  void Stand(double t, double u, BodyPose* pose) const {
    pose->roll = 0.02 * s_.bounce * std::sin(kTwoPi * 0.23 * t);
    pose->SetSpine(s_.posture + p_.lean, 0.02 * std::sin(kTwoPi * 0.17 * t));
    pose->SetHead(0.05 * std::sin(kTwoPi * 0.11 * t), 0.2 * std::sin(kTwoPi * 0.09 * t));
    const double w = Window(u, p_.onset, p_.event_length, 0.12);
    if (p_.raise_left > 0) pose->SetArm(Side::kLeft, ArmRest(), p_.raise_left * w, s_.elbow_rest * (1 - w));
    if (p_.raise_right > 0) pose->SetArm(Side::kRight, ArmRest(), p_.raise_right * w, s_.elbow_rest * (1 - w));
  }

  void Wave(double t, double u, BodyPose* pose) const {
    const double w = Window(u, p_.onset, p_.event_length, 0.1);
    const double elev = Lerp(ArmRest(), 2.35 + (p_.raise_side == p_.side ? p_.arm_raise : 0.0), w);
    const double elbow = Lerp(s_.elbow_rest, 0.7 + 0.4 * p_.amplitude * std::sin(kTwoPi * p_.tempo * t), w);
    pose->SetArm(p_.side, elev, 0.25 * w, elbow);
    pose->SetHead(0, (p_.side == Side::kLeft ? 0.15 : -0.15) * w);
  }

  void RaiseArms(double u, BodyPose* pose) const {
    const double w = Window(u, p_.onset, p_.event_length, 0.15);
    const double top = std::min(2.9, 2.3 * p_.amplitude);
    for (Side side : {Side::kLeft, Side::kRight}) {
      if (!p_.both_sides && side != p_.side) continue;
      const double raise = side == p_.raise_side ? p_.arm_raise : 0.0;
      pose->SetArm(side, Lerp(ArmRest(), top + raise, w), 0.35 * w * (1 - p_.arm_spread), s_.elbow_rest * (1 - 0.7 * w));
    }
  }

  void Squat(double t, BodyPose* pose) const {
    const double ph = std::fmod(t * p_.tempo, 1.0);
    const double d = 0.5 * (1 - std::cos(kTwoPi * ph));
    const double k = p_.squat_depth * d;
    const double alpha = 0.55 * k, beta = 0.45 * k;
    // The forward lean: the pelvis pitches (squat_pitch_share of it), the
    // spine bends by the rest.
    const double lean = 0.45 * alpha;
    pose->pitch = lean * s_.squat_pitch_share;
    const double trunk = s_.posture + p_.lean;
    for (Side side : {Side::kLeft, Side::kRight}) {
      pose->SetLeg(side, alpha + pose->pitch + trunk, s_.stance_width + 0.12 * d, k, -beta);
      pose->SetArm(side, ArmRest(), p_.arm_swing * 1.3 * d * p_.amplitude + s_.squat_reach * k, s_.elbow_rest);
    }
    pose->SetSpine(trunk + lean * (1.0 - s_.squat_pitch_share));
    pose->SetHead(-0.3 * d);
  }

  void Jump(double t, BodyPose* pose, RootIntent* root) const {
    const double cycle = 1.0 / p_.tempo;
    const double flight = 2.0 * std::sqrt(2.0 * p_.jump_height / 9.81);
    const double ground = std::max(0.2, cycle - flight);
    const double pre = 0.6 * ground, post = 0.4 * ground;
    const double tc = std::fmod(t, cycle);
    const double crouch = 0.7 + 1.6 * p_.jump_height;
    double k = 0.05, swing = 0, ankle = 0;
    if (tc < pre) {
      const double v = tc / pre;
      k = crouch * std::sin(kPi * v);
      swing = -0.7 * p_.arm_swing * std::sin(kPi * std::min(1.0, v / 0.6)) * (v < 0.6 ? 1.0 : 0.0) +
              2.2 * p_.arm_swing * SmoothStep((v - 0.6) / 0.4);
    } else if (tc < pre + flight) {
      const double v = (tc - pre) / flight;
      root->air = 4 * p_.jump_height * v * (1 - v);
      k = 0.15 + 0.3 * std::sin(kPi * v);
      ankle = 0.4 * std::sin(kPi * v);
      swing = 2.2 * p_.arm_swing * (1 - SmoothStep(v));
    } else {
      const double v = std::min(1.0, (tc - pre - flight) / post);
      k = 0.8 * crouch * std::sin(kPi * v) + 0.05;
    }
    const double alpha = 0.55 * k, beta = 0.45 * k;
    pose->pitch = 0.4 * alpha;
    for (Side side : {Side::kLeft, Side::kRight}) {
      pose->SetLeg(side, alpha + pose->pitch, s_.stance_width, k, ankle - beta);
      pose->SetArm(side, ArmRest() + 0.2 * std::max(0.0, swing), swing, s_.elbow_rest + 0.2);
    }
  }

  void Kick(double u, BodyPose* pose) const {
    const double w = Window(u, p_.onset, p_.event_length, 0.02);
    const double v = Clamp01((u - p_.onset) / p_.event_length);
    const double s = std::sin(kPi * v) * w;
    const double knee = 2.2 * s * (1 - s) + 0.05;
    pose->SetLeg(p_.side, p_.kick_height * s, 0.02, knee, 0.5 * s);
    pose->SetLeg(Other(p_.side), 0.05 * s, s_.stance_width, 0.15 * s + 0.04, -0.05 * s);
    pose->pitch = -0.2 * s;
    for (Side side : {Side::kLeft, Side::kRight})
      pose->SetArm(side, ArmRest() + 0.6 * s * p_.arm_swing, 0.3 * s, s_.elbow_rest + 0.5 * s);
  }

  void Punch(double t, BodyPose* pose) const {
    const double ph = std::fmod(t * p_.tempo, 1.0);
    const double ext = ph < 0.5 ? std::sin(kPi * ph / 0.5) : 0.0;
    for (Side side : {Side::kLeft, Side::kRight}) {
      const bool active = side == p_.side;
      const double e = active ? ext : 0.0;
      const double raise = side == p_.raise_side ? p_.arm_raise : 0.0;
      pose->SetArm(side, Lerp(0.35, 0.2, e), Lerp(0.9, 1.45 + raise, e) + 0.5 * raise * (1 - e), Lerp(1.9, 0.08, e));
    }
    pose->SetSpine(s_.posture + p_.lean + 0.05, 0, (p_.side == Side::kLeft ? -0.3 : 0.3) * ext);
    pose->SetLeg(Side::kLeft, 0.22, s_.stance_width, 0.2, -0.1);
    pose->SetLeg(Side::kRight, -0.15, s_.stance_width, 0.2, 0.05);
  }

  void TurnInPlace(double t, double u, BodyPose* pose) const {
    const double activity = std::sin(kPi * Clamp01(u));
    const double phi = kTwoPi * 0.8 * p_.tempo * t;
    for (Side side : {Side::kLeft, Side::kRight}) {
      const double ph = side == Side::kLeft ? phi : phi + kPi;
      const double lift = std::max(0.0, std::cos(ph));
      pose->SetLeg(side, 0.25 * activity * lift, s_.stance_width, 0.04 + 0.5 * activity * lift, 0.1 * lift);
      pose->SetArm(side, ArmRest() + 0.1 * activity, 0.1 * activity * std::sin(ph), s_.elbow_rest);
    }
    pose->SetHead(0, 0.25 * activity * (p_.turn > 0 ? 1 : -1));
  }

  void SideStep(double t, BodyPose* pose, RootIntent* root) const {
    const double ph = std::fmod(t * p_.tempo, 1.0);
    const double amp = std::atan(p_.step_length / 0.9) * 0.9;
    const Side lead = p_.side;
    const double a_lead = ph < 0.5 ? amp * std::sin(kPi * ph / 0.5) : 0.0;
    const double a_trail = ph >= 0.5 ? amp * std::sin(kPi * (ph - 0.5) / 0.5) : 0.0;
    pose->SetLeg(lead, 0.05, s_.stance_width + a_lead, 0.1 + 0.4 * a_lead, 0);
    pose->SetLeg(Other(lead), 0.05, s_.stance_width + 0.5 * a_trail, 0.1 + 0.4 * a_trail, 0);
    for (Side side : {Side::kLeft, Side::kRight})
      pose->SetArm(side, ArmRest() + p_.arm_swing * 0.3 * (a_lead + a_trail), 0.1, s_.elbow_rest + 0.3);
    root->left_speed = (lead == Side::kLeft ? 1 : -1) * p_.step_length * p_.tempo;
  }

  void Bow(double u, BodyPose* pose) const {
    const double w = Window(u, p_.onset, p_.event_length, 0.18);
    const double bend = (0.55 * p_.amplitude + p_.lean) * w;
    pose->SetSpine(s_.posture + bend);
    pose->pitch = 0.6 * bend;
    pose->SetHead(0.35 * bend);
    for (Side side : {Side::kLeft, Side::kRight}) {
      pose->SetArm(side, ArmRest(), 0.9 * (pose->pitch + bend), s_.elbow_rest);
      pose->SetLeg(side, pose->pitch, s_.stance_width, 0.1 * w, 0);
    }
  }

  void ArmCircles(double t, BodyPose* pose) const {
    const double phi = kTwoPi * p_.tempo * t;
    const double r = 0.45 * p_.amplitude;
    const double dir = p_.side == Side::kLeft ? 1.0 : -1.0;  // direction of circling
    for (Side side : {Side::kLeft, Side::kRight}) {
      const double raise = side == p_.raise_side ? p_.arm_raise : 0.0;
      pose->SetArm(side, 1.5708 + p_.arm_spread + raise + r * std::cos(phi), dir * r * std::sin(phi), 0.1);
    }
  }

  const ActionParams& p_;
  const Style& s_;
  const double d_;
};

void AddWobble(const Style& s, double t, BodyPose* pose) {
  for (int j = 1; j < motion::kNumJoints; ++j) {
    const auto& a = s.wobble_amp[j];
    const auto& f = s.wobble_freq[j];
    const auto& ph = s.wobble_phase[j];
    const auto& o = s.offset[j];
    pose->local[j] = pose->local[j] * RotX(a[0] * std::sin(kTwoPi * f[0] * t + ph[0]) + o[0]) *
                     RotY(a[1] * std::sin(kTwoPi * f[1] * t + ph[1]) + o[1]) *
                     RotZ(a[2] * std::sin(kTwoPi * f[2] * t + ph[2]) + o[2]);
  }
}

}  // namespace

const char* ActionName(Action a) {
  switch (a) {
    case Action::kWalk: return "walk";
    case Action::kJog: return "jog";
    case Action::kStand: return "stand";
    case Action::kWave: return "wave";
    case Action::kRaiseArms: return "raise_arms";
    case Action::kSquat: return "squat";
    case Action::kJump: return "jump";
    case Action::kKick: return "kick";
    case Action::kPunch: return "punch";
    case Action::kTurnInPlace: return "turn_in_place";
    case Action::kSideStep: return "side_step";
    case Action::kBow: return "bow";
    case Action::kArmCircles: return "arm_circles";
  }
  return "?";
}

const std::vector<Action>& AllActions() {
  static const std::vector<Action> kAll = {
      Action::kWalk, Action::kJog, Action::kStand, Action::kWave, Action::kRaiseArms,
      Action::kSquat, Action::kJump, Action::kKick, Action::kPunch, Action::kTurnInPlace,
      Action::kSideStep, Action::kBow, Action::kArmCircles};
  return kAll;
}

Style Style::Random(Rng& rng) {
  Style s;
  s.arm_hang = rng.Uniform(0.08, 0.25);
  s.elbow_rest = rng.Uniform(0.12, 0.4);
  s.posture = rng.Uniform(-0.03, 0.08);
  s.bounce = rng.Uniform(0.7, 1.3);
  s.stance_width = rng.Uniform(0.02, 0.09);
  for (int j = 1; j < motion::kNumJoints; ++j)
    for (int k = 0; k < 3; ++k) {
      s.wobble_amp[j][k] = rng.Uniform(0.0, 0.035);
      s.wobble_freq[j][k] = rng.Uniform(0.2, 0.9);
      s.wobble_phase[j][k] = rng.Uniform(0, kTwoPi);
    }
  return s;
}

void Style::AddPoseVariety(double variety, Rng& rng) {
  if (!(variety > 0)) return;
  const double v = std::min(1.0, variety);
  arm_hang += v * rng.Uniform(-0.05, 0.25);
  elbow_rest += v * rng.Uniform(-0.08, 0.25);
  swing_twist_mix = v * rng.Uniform(-0.2, 0.7);
  for (double& tw : arm_twist) tw = v * rng.Uniform(-0.6, 0.6);
  // Shares of a spine bend, from all in one joint to evenly spread.
  std::array<double, 3> w;
  double sum = 0;
  for (double& x : w) sum += (x = rng.Uniform(0.05, 1.0));
  for (int k = 0; k < 3; ++k) spine_share[k] = Lerp(1.0, 3.0 * w[k] / sum, v);
  squat_pitch_share = Lerp(1.0, rng.Uniform(0.0, 1.0), v);
  squat_reach = Lerp(0.2, rng.Uniform(-0.1, 0.4), v);
  // Constant offsets, largest where people differ most (arms, wrists, head).
  for (int j = 1; j < motion::kNumJoints; ++j) {
    const std::string_view name = motion::kJointNames[j];
    double amp = 0.05;
    if (name.find("spine") != std::string_view::npos) amp = 0.06;
    else if (name == "neck" || name == "head" || name.find("collar") != std::string_view::npos) amp = 0.12;
    else if (name.find("shoulder") != std::string_view::npos || name.find("elbow") != std::string_view::npos) amp = 0.15;
    else if (name.find("wrist") != std::string_view::npos) amp = 0.3;
    else if (name.find("knee") != std::string_view::npos) amp = 0.04;
    else if (name.find("ankle") != std::string_view::npos) amp = 0.1;
    else if (name.find("foot") != std::string_view::npos) amp = 0.15;
    for (double& x : offset[j]) x = v * rng.Uniform(-amp, amp);
  }
}

void Style::AddGaitVariety(double variety, Rng& rng) {
  if (!(variety > 0)) return;
  const double v = std::min(1.0, variety);
  knee_swing = Lerp(1.0, rng.Uniform(0.45, 1.25), v);
  hip_swing = Lerp(1.0, rng.Uniform(0.8, 1.25), v);
  step_surge = v * rng.Uniform(0.0, 0.7);
}

double DurationOf(const ActionParams& p) {
  switch (p.action) {
    case Action::kWalk: case Action::kJog: case Action::kSquat: case Action::kJump:
    case Action::kPunch: case Action::kSideStep: case Action::kArmCircles:
      return p.cycles / p.tempo;
    default:
      return p.duration;
  }
}

ActionParams RandomParams(Action action, Rng& rng) {
  ActionParams p;
  p.action = action;
  p.side = rng.Chance(0.5) ? Side::kLeft : Side::kRight;
  p.raise_side = p.side;
  p.heading = rng.Uniform(-kPi, kPi);
  p.x = rng.Uniform(-2, 2);
  p.y = rng.Uniform(-2, 2);
  p.amplitude = rng.Uniform(0.8, 1.2);
  p.duration = rng.Uniform(2.5, 5.0);
  p.onset = rng.Uniform(0.15, 0.35);
  p.event_length = rng.Uniform(0.35, 0.5);
  switch (action) {
    case Action::kWalk:
      p.tempo = rng.Uniform(1.6, 2.1);
      p.cycles = rng.Int(4) + 5;
      p.step_length = rng.Uniform(0.55, 0.8);
      break;
    case Action::kJog:
      p.tempo = rng.Uniform(2.5, 3.0);
      p.cycles = rng.Int(5) + 6;
      p.step_length = rng.Uniform(0.8, 1.1);
      break;
    case Action::kWave: p.tempo = rng.Uniform(1.5, 2.8); p.event_length = rng.Uniform(0.45, 0.6); break;
    case Action::kRaiseArms: p.both_sides = rng.Chance(0.5); break;
    case Action::kSquat:
      p.tempo = rng.Uniform(0.35, 0.6);
      p.cycles = rng.Int(2) + 1;
      p.squat_depth = rng.Uniform(1.2, 2.2);
      break;
    case Action::kJump:
      p.tempo = rng.Uniform(0.6, 0.9);
      p.cycles = rng.Int(3) + 1;
      p.jump_height = rng.Uniform(0.12, 0.3);
      break;
    case Action::kKick:
      p.kick_height = rng.Uniform(0.8, 1.3);
      p.event_length = rng.Uniform(0.25, 0.35);
      break;
    case Action::kPunch: p.tempo = rng.Uniform(0.8, 1.6); p.cycles = rng.Int(4) + 2; break;
    case Action::kTurnInPlace:
      p.turn = (rng.Chance(0.5) ? 1 : -1) * rng.Uniform(1.2, 3.1);
      p.tempo = rng.Uniform(1.2, 1.8);
      break;
    case Action::kSideStep:
      p.tempo = rng.Uniform(0.8, 1.3);
      p.cycles = rng.Int(3) + 3;
      p.step_length = rng.Uniform(0.3, 0.5);
      break;
    case Action::kBow: p.amplitude = rng.Uniform(0.8, 1.6); break;
    case Action::kArmCircles: p.tempo = rng.Uniform(0.7, 1.4); p.cycles = rng.Int(4) + 3; break;
    case Action::kStand: p.duration = rng.Uniform(2.5, 4.5); break;
  }
  return p;
}

absl::StatusOr<motion::Motion> Synthesize(const ActionParams& params, const Style& style,
                                          const motion::Skeleton& skeleton, double fps) {
  const double duration = DurationOf(params);
  if (!(duration > 0.1) || !(duration < 120) || !(fps > 0))
    return absl::InvalidArgumentError(absl::StrFormat(
        "action '%s' has an invalid duration %g s or fps %g", ActionName(params.action), duration, fps));
  const int frames = static_cast<int>(std::round(duration * fps)) + 1;
  motion::Motion m = motion::Motion::Zeros(frames, fps);
  ActionProgram program(params, style);
  Vec3 ground{params.x, params.y, 0};
  const int feet[] = {*motion::JointIndex("left_ankle"), *motion::JointIndex("right_ankle"),
                      *motion::JointIndex("left_foot"), *motion::JointIndex("right_foot")};
  const double ankle_height = 0.08, foot_height = 0.025;
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    BodyPose pose;
    RootIntent root;
    program.Eval(t, &pose, &root);
    AddWobble(style, t, &pose);
    const Mat3 root_rot = RotZ(root.heading) * pose.RootTilt();
    m.SetRotation(f, 0, motion::MatrixToAxisAngle(root_rot));
    for (int j = 1; j < motion::kNumJoints; ++j)
      m.SetRotation(f, j, motion::MatrixToAxisAngle(pose.local[j]));
    if (f > 0) {
      const Mat3 h = RotZ(root.heading);
      ground = ground + h * Vec3{0, -1, 0} * (root.forward_speed / fps) +
               h * Vec3{1, 0, 0} * (root.left_speed / fps);
    }
    // Plant the lowest foot joint on the floor, then add flight.
    const motion::FramePose fp = motion::ForwardKinematicsFrame(
        skeleton, &m.poses[static_cast<size_t>(f) * motion::kPoseDims], {ground.x, ground.y, 0});
    double lift = -1e9;
    for (int k = 0; k < 4; ++k)
      lift = std::max(lift, (k < 2 ? ankle_height : foot_height) - fp.position[feet[k]].z);
    m.SetTranslation(f, {ground.x, ground.y, lift + root.air});
  }
  return m;
}

}  // namespace motionedit::data
