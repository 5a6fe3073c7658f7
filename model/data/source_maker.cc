#include "model/data/source_maker.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

#include "absl/strings/str_format.h"
#include "model/data/actions.h"
#include "model/data/free_gesture.h"
#include "model/data/ops/posed.h"
#include "model/data/rng.h"
#include "model/motion/motion_file.h"
#include "model/motion/resample.h"
#include "model/softdtw/parallel_for.h"

namespace motionedit::data {
namespace {

using motion::Mat3;
using motion::Vec3;

constexpr double kDeg = M_PI / 180.0;
// Joints carried by the upper body when two actions are layered.
constexpr int kUpperBody[] = {12, 13, 14, 15, 16, 17, 18, 19, 20, 21};
// Actions whose upper body layers well over another's lower body.
const Action kUpperActions[] = {Action::kWave, Action::kRaiseArms, Action::kPunch, Action::kArmCircles,
                                Action::kStand, Action::kWalk};

Vec3 RandomRotation(Rng& rng, double max_deg) {
  return {rng.Uniform(-max_deg, max_deg) * kDeg, rng.Uniform(-max_deg, max_deg) * kDeg,
          rng.Uniform(-max_deg, max_deg) * kDeg};
}

void PreRotate(motion::Motion& m, int f, int joint, const Vec3& aa) {
  m.SetRotation(f, joint, motion::MatrixToAxisAngle(motion::AxisAngleToMatrix(aa) *
                                                    motion::AxisAngleToMatrix(m.Rotation(f, joint))));
}

// The joint variety's full ranges (degrees about the joint's own x, y, z: for
// a leg joint flexion, twist about the bone, abduction; for an arm joint
// twist about the bone, flexion, elevation) and whether the joint also
// drifts within the clip (by up to half its range).
struct JointRestRange {
  int joint;
  std::array<double, 3> max_deg;
  bool drifts;
};
constexpr JointRestRange kJointRestRanges[] = {
    {1, {5, 15, 5}, false},   {2, {5, 15, 5}, false},    // hips: turned out or in
    {4, {3, 8, 3}, false},    {5, {3, 8, 3}, false},     // knees: off the hinge
    {7, {8, 10, 8}, false},   {8, {8, 10, 8}, false},    // ankles
    {10, {10, 10, 10}, false}, {11, {10, 10, 10}, false}, // feet
    {16, {15, 10, 10}, true}, {17, {15, 10, 10}, true},  // shoulders
    {18, {40, 10, 15}, true}, {19, {40, 10, 15}, true},  // elbows: forearm twist, carrying angle
    {20, {20, 20, 25}, true}, {21, {20, 20, 25}, true},  // wrists
};

// Carries every limb joint off the generator's axes (SourceVariety::joint_rest
// = `scale`): a constant offset in the joint's own frame and, where the range
// drifts, a slow sine on each axis.
void AddJointRest(motion::Motion& m, double scale, Rng& rng) {
  const double s = scale * rng.Uniform(0.3, 1.0);
  const int n = m.num_frames;
  for (const JointRestRange& r : kJointRestRanges) {
    std::array<double, 3> rest, drift, phase;
    for (int a = 0; a < 3; ++a) {
      rest[a] = rng.Uniform(-1, 1) * r.max_deg[a] * s * kDeg;
      drift[a] = r.drifts ? rng.Uniform(-0.5, 0.5) * r.max_deg[a] * s * kDeg : 0.0;
      phase[a] = rng.Uniform(0, 2 * M_PI);
    }
    const double cycles = rng.Uniform(0.3, 1.5);
    for (int f = 0; f < n; ++f) {
      std::array<double, 3> v;
      for (int a = 0; a < 3; ++a) v[a] = rest[a] + drift[a] * std::sin(2 * M_PI * cycles * f / n + phase[a]);
      const Vec3 aa{v[0], v[1], v[2]};
      m.SetRotation(f, r.joint, motion::MatrixToAxisAngle(motion::AxisAngleToMatrix(m.Rotation(f, r.joint)) *
                                                          motion::AxisAngleToMatrix(aa)));
    }
  }
}

// Plays the clip at a speed that drifts smoothly (by up to `share` either
// way), keeping its length in frames: output frame k samples the input at a
// warped time.
motion::Motion Warp(const motion::Motion& m, double share, Rng& rng) {
  const int n = m.num_frames;
  const double cycles = rng.Uniform(0.5, 2.0), phase = rng.Uniform(0, 2 * M_PI);
  std::vector<double> rate(n), t(n, 0.0);
  for (int k = 0; k < n; ++k) rate[k] = 1 + share * std::sin(2 * M_PI * cycles * k / n + phase);
  for (int k = 1; k < n; ++k) t[k] = t[k - 1] + rate[k];
  const double scale = (n - 1) / std::max(1e-9, t[n - 1]);
  motion::Motion out = m;
  for (int k = 0; k < n; ++k) {
    const double x = std::clamp(t[k] * scale, 0.0, n - 1.0);
    const int i0 = static_cast<int>(x), i1 = std::min(n - 1, i0 + 1);
    const double a = x - i0;
    for (int j = 0; j < motion::kNumJoints; ++j)
      out.SetRotation(k, j, motion::QuatToAxisAngle(motion::Slerp(motion::AxisAngleToQuat(m.Rotation(i0, j)),
                                                                  motion::AxisAngleToQuat(m.Rotation(i1, j)), a)));
    out.SetTranslation(k, m.Translation(i0) * (1 - a) + m.Translation(i1) * a);
  }
  return out;
}

Style VariedStyle(Rng& rng) {
  Style style = Style::Random(rng);
  style.AddPoseVariety(rng.Uniform(0.3, 1.0), rng);
  style.AddGaitVariety(rng.Uniform(0.3, 1.0), rng);
  return style;
}

}  // namespace

absl::StatusOr<MadeSource> MakeSourceClip(uint64_t seed, int index, double fps, int max_frames,
                                          const SourceVariety& variety) {
  const double free_arms = variety.free_arms;
  if (!(free_arms >= 0 && free_arms <= 1))
    return absl::InvalidArgumentError(absl::StrFormat("the free-arms share must be in [0, 1], got %g", free_arms));
  if (!(variety.joint_rest >= 0 && variety.joint_rest <= 1))
    return absl::InvalidArgumentError(
        absl::StrFormat("the joint variety must be in [0, 1], got %g", variety.joint_rest));
  Rng rng = Rng::For(seed, /*stream=*/20, static_cast<uint64_t>(index));
  const motion::Skeleton& skeleton = motion::Skeleton::Default();
  const Action action = rng.Pick(AllActions());
  const Style style = VariedStyle(rng);
  MadeSource out;
  out.name = ActionName(action);
  absl::StatusOr<motion::Motion> m;
  for (int attempt = 0;; ++attempt) {
    ActionParams p = RandomParams(action, rng);
    p.cycles *= rng.Uniform(1.0, 2.0);  // longer clips leave room for windows and tempo edits
    m = Synthesize(p, style, skeleton, fps);
    if (!m.ok()) return m.status();
    if (m->num_frames <= max_frames) break;
    if (attempt == 20) {
      m = motion::Retime(*m, max_frames);
      if (!m.ok()) return m.status();
      break;
    }
  }
  // Layered: the upper body of another action over this one's lower body.
  if (rng.Chance(0.35)) {
    const Action upper = rng.Pick(std::vector<Action>(std::begin(kUpperActions), std::end(kUpperActions)));
    auto u = Synthesize(RandomParams(upper, rng), style, skeleton, fps);
    if (!u.ok()) return u.status();
    auto fitted = motion::Retime(*u, m->num_frames);
    if (!fitted.ok()) return fitted.status();
    for (int f = 0; f < m->num_frames; ++f)
      for (int j : kUpperBody) m->SetRotation(f, j, fitted->Rotation(f, j));
    out.name += std::string("+") + ActionName(upper);
  }
  // Free gestures: one arm or both, drawn from a stream of their own.
  if (free_arms > 0) {
    Rng g = Rng::For(seed, /*stream=*/21, static_cast<uint64_t>(index));
    if (g.Chance(free_arms)) {
      const int which = g.Int(3);  // left, right, both
      if (which != 1) AddFreeArmGesture(*m, Side::kLeft, g);
      if (which != 0) AddFreeArmGesture(*m, Side::kRight, g);
      out.name += "+free_arms";
    }
  }
  // Limb joints off the generator's axes, drawn from a stream of their own.
  if (variety.joint_rest > 0) {
    Rng g = Rng::For(seed, /*stream=*/22, static_cast<uint64_t>(index));
    AddJointRest(*m, variety.joint_rest, g);
  }
  // Resting angles away from zero, as a real body carries its neck, collars and spine.
  const Vec3 neck = RandomRotation(rng, 12), head = RandomRotation(rng, 10), lc = RandomRotation(rng, 10),
             rc = RandomRotation(rng, 10), s1 = RandomRotation(rng, 4), s2 = RandomRotation(rng, 4),
             s3 = RandomRotation(rng, 4);
  for (int f = 0; f < m->num_frames; ++f) {
    PreRotate(*m, f, 12, neck);
    PreRotate(*m, f, 15, head);
    PreRotate(*m, f, 13, lc);
    PreRotate(*m, f, 14, rc);
    PreRotate(*m, f, 3, s1);
    PreRotate(*m, f, 6, s2);
    PreRotate(*m, f, 9, s3);
  }
  if (rng.Chance(0.6)) *m = Warp(*m, rng.Uniform(0.05, 0.15), rng);
  // Capture jitter: a fraction of a degree, frame to frame.
  const double jitter = rng.Uniform(0.0, 0.4);
  for (int f = 0; f < m->num_frames; ++f)
    for (int j = 1; j < motion::kNumJoints; ++j) PreRotate(*m, f, j, RandomRotation(rng, jitter));
  if (rng.Chance(0.5)) {
    *m = ops::MirrorMotion(*m);
    out.name += "-mirrored";
  }
  out.motion = *std::move(m);
  return out;
}

absl::Status WriteSourceClips(const std::string& dir, uint64_t seed, int count, double fps, int max_frames,
                              int num_threads, const SourceVariety& variety) {
  if (count <= 0) return absl::InvalidArgumentError(absl::StrFormat("--clips must be > 0, got %d", count));
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return absl::InternalError(absl::StrFormat("cannot create %s: %s", dir, ec.message()));
  std::vector<absl::Status> errors(count);
  softdtw::internal::ParallelFor(count, num_threads, [&](int i, int) {
    auto clip = MakeSourceClip(seed, i, fps, max_frames, variety);
    if (!clip.ok()) {
      errors[i] = clip.status();
      return;
    }
    motion::WriteOptions w;
    w.compress_npz = true;
    errors[i] = motion::WriteMotionFile(absl::StrFormat("%s/%05d-%s.npz", dir, i, clip->name), clip->motion,
                                        motion::Skeleton::Default(), w);
  });
  for (int i = 0; i < count; ++i)
    if (!errors[i].ok()) return absl::Status(errors[i].code(), absl::StrFormat("clip %d: %s", i, errors[i].message()));
  return absl::OkStatus();
}

}  // namespace motionedit::data
