#include "model/data/free_gesture.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace motionedit::data {
namespace {

constexpr double kTwoPi = 2 * M_PI;

struct ArmKey {
  double t = 0;  // seconds
  double elevation = 0, swing = 0, elbow = 0, twist = 0;
};

double Ease(double x) { return x * x * (3 - 2 * x); }

// A key pose: half of them low (the hands in front of the body, at the hips,
// crossed), half anywhere the arm reaches.
ArmKey DrawKey(double t, Rng& rng) {
  ArmKey k;
  k.t = t;
  k.elevation = rng.Chance(0.5) ? rng.Uniform(0.05, 1.2) : rng.Uniform(0.05, kFreeMaxElevation);
  k.swing = rng.Uniform(kFreeMinSwing, kFreeMaxSwing);
  k.elbow = rng.Uniform(0.0, kFreeMaxElbow);
  k.twist = rng.Uniform(-kFreeMaxTwist, kFreeMaxTwist);
  return k;
}

}  // namespace

void AddFreeArmGesture(motion::Motion& m, Side side, Rng& rng) {
  if (m.num_frames <= 0 || !(m.fps > 0)) return;
  const double duration = (m.num_frames - 1) / m.fps;
  // Key poses every 0.5-1.6 s, a third of them holding the previous pose.
  std::vector<ArmKey> keys = {DrawKey(0, rng)};
  while (keys.back().t < duration) {
    const double t = keys.back().t + rng.Uniform(0.5, 1.6);
    ArmKey k = rng.Chance(0.33) ? keys.back() : DrawKey(t, rng);
    k.t = t;
    keys.push_back(k);
  }
  // Beats: a small elbow and swing oscillation, as a hand that talks.
  const double beat_amp = rng.Chance(0.5) ? rng.Uniform(0.05, 0.25) : 0.0;
  const double beat_hz = rng.Uniform(1.0, 3.0), beat_phase = rng.Uniform(0, kTwoPi);
  const bool left = side == Side::kLeft;
  const int joints[] = {left ? 13 : 14, left ? 16 : 17, left ? 18 : 19, left ? 20 : 21};
  size_t k = 0;
  for (int f = 0; f < m.num_frames; ++f) {
    const double t = f / m.fps;
    while (k + 2 < keys.size() && keys[k + 1].t <= t) ++k;
    const ArmKey &a = keys[k], &b = keys[k + 1];
    const double w = Ease(std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0));
    const double beat = beat_amp * std::sin(kTwoPi * beat_hz * t + beat_phase);
    BodyPose pose;
    pose.SetArm(side, a.elevation + w * (b.elevation - a.elevation),
                std::clamp(a.swing + w * (b.swing - a.swing) + 0.5 * beat, kFreeMinSwing, kFreeMaxSwing),
                std::clamp(a.elbow + w * (b.elbow - a.elbow) + beat, 0.0, kFreeMaxElbow),
                a.twist + w * (b.twist - a.twist));
    for (int j : joints) m.SetRotation(f, j, motion::MatrixToAxisAngle(pose.local[j]));
  }
}

}  // namespace motionedit::data
