// Helpers shared by the edit operators (ops_internal.h).
#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "model/data/ops/foot_lock.h"
#include "model/data/ops/ops_internal.h"

namespace motionedit::data::ops {

using motion::Mat3;
using motion::Vec3;

motion::Motion Frames(const motion::Motion& clip, int from, int count) {
  motion::Motion w = motion::Motion::Zeros(count, clip.fps);
  std::copy_n(clip.poses.begin() + static_cast<size_t>(from) * motion::kPoseDims,
              static_cast<size_t>(count) * motion::kPoseDims, w.poses.begin());
  std::copy_n(clip.trans.begin() + static_cast<size_t>(from) * 3, static_cast<size_t>(count) * 3, w.trans.begin());
  return w;
}

motion::Motion OpContext::Window() const { return Frames(clip, start, frames); }

absl::Status NotApplicable(const std::string& family, const std::string& why) {
  return absl::FailedPreconditionError(absl::StrFormat("%s does not apply to this source: %s", family, why));
}

double ArmElevation(const PosedMotion& m, int frame, int side) {
  const Vec3 down = (m.R(frame, kSpine3) * Vec3{0, 1, 0}) * -1.0;
  return AngleBetween(m.P(frame, Elbow(side)) - m.P(frame, Shoulder(side)), down);
}

double TrunkPitch(const PosedMotion& m, int frame) {
  const Vec3 up = m.R(frame, kSpine3) * Vec3{0, 1, 0};
  const Vec3 f = m.R(frame, kPelvis) * Vec3{0, 0, 1};
  const Vec3 fwd = Normalized({f.x, f.y, 0});
  return std::atan2(up.Dot(fwd), up.z);
}

std::vector<double> DrawEnvelope(int n, double fps, Rng& rng) {
  if (rng.Chance(0.55) || n < 3 * fps) return WindowEnvelope(n, 0, n, 0);
  const int ramp = static_cast<int>(std::lround(rng.Uniform(0.25, 0.5) * fps));
  const int length = static_cast<int>(rng.Uniform(0.6, 0.9) * n);
  const int start = rng.Int(n - length + 1);
  return WindowEnvelope(n, start, start + length, ramp);
}

namespace {

constexpr int kPairs[8][2] = {{1, 2}, {4, 5}, {7, 8}, {10, 11}, {13, 14}, {16, 17}, {18, 19}, {20, 21}};

Vec3 Reflect(const Vec3& aa) { return {aa.x, -aa.y, -aa.z}; }

}  // namespace

void MirrorLimbs(motion::Motion& m, bool arms) {
  for (int f = 0; f < m.num_frames; ++f)
    for (const auto& pair : kPairs) {
      const bool arm = pair[0] >= 13;
      if (arm != arms) continue;
      const Vec3 a = m.Rotation(f, pair[0]), b = m.Rotation(f, pair[1]);
      m.SetRotation(f, pair[0], Reflect(b));
      m.SetRotation(f, pair[1], Reflect(a));
    }
}

motion::Motion MirrorMotion(const motion::Motion& src) {
  motion::Motion m = src;
  const Vec3 f = motion::AxisAngleToMatrix(src.Rotation(0, 0)) * Vec3{0, 0, 1};
  const Vec3 fwd = Normalized({f.x, f.y, 0});
  const Vec3 n{-fwd.y, fwd.x, 0};  // horizontal, across the heading
  Mat3 reflect_world, reflect_body;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double ni = i == 0 ? n.x : i == 1 ? n.y : n.z, nj = j == 0 ? n.x : j == 1 ? n.y : n.z;
      reflect_world.m[i][j] = (i == j ? 1.0 : 0.0) - 2 * ni * nj;
      reflect_body.m[i][j] = i == j ? (i == 0 ? -1.0 : 1.0) : 0.0;
    }
  const Vec3 t0 = src.Translation(0);
  for (int k = 0; k < m.num_frames; ++k) {
    const Mat3 r = motion::AxisAngleToMatrix(src.Rotation(k, 0));
    m.SetRotation(k, 0, motion::MatrixToAxisAngle(reflect_world * r * reflect_body));
    m.SetTranslation(k, t0 + reflect_world * (src.Translation(k) - t0));
    for (int j : {3, 6, 9, 12, 15}) m.SetRotation(k, j, Reflect(src.Rotation(k, j)));
  }
  MirrorLimbs(m, true);
  MirrorLimbs(m, false);
  return m;
}

namespace {

// Largest local rotation angle, degrees, a joint may take (beyond what the
// source itself shows).
double LimitDegrees(int joint) {
  switch (joint) {
    case kLeftHip: case kRightHip: return 125;
    case kLeftKnee: case kRightKnee: return 160;
    case kSpine1: case kSpine2: case kSpine3: return 55;
    case kLeftAnkle: case kRightAnkle: return 70;
    case kLeftFoot: case kRightFoot: return 60;
    case kNeck: case kHead: return 65;
    case kLeftCollar: case kRightCollar: return 40;
    case kLeftElbow: case kRightElbow: return 165;
    case kLeftWrist: case kRightWrist: return 100;
    default: return 360;
  }
}

}  // namespace

absl::Status CheckPlausible(const std::string& family, const motion::Motion& source, const motion::Motion& target,
                            const motion::Skeleton& skeleton) {
  constexpr double kDeg = 180.0 / M_PI;
  for (int j = 1; j < motion::kNumJoints; ++j) {
    double source_max = 0, source_min_flex = 0;
    for (int f = 0; f < source.num_frames; ++f) {
      source_max = std::max(source_max, source.Rotation(f, j).Norm() * kDeg);
      source_min_flex = std::min(source_min_flex, source.Rotation(f, j).x * kDeg);
    }
    const double allowed = std::max(LimitDegrees(j), source_max + 3);
    for (int f = 0; f < target.num_frames; ++f) {
      const Vec3 aa = target.Rotation(f, j);
      if (aa.Norm() * kDeg > allowed)
        return NotApplicable(family, absl::StrFormat("the %s would turn %.0f degrees at frame %d (limit %.0f)",
                                                     motion::kJointNames[j], aa.Norm() * kDeg, f, allowed));
      if ((j == kLeftKnee || j == kRightKnee) && aa.x * kDeg < std::min(-12.0, source_min_flex - 3))
        return NotApplicable(family, absl::StrFormat("the %s would bend backwards at frame %d", motion::kJointNames[j], f));
    }
  }
  const PosedMotion s(source, skeleton), t(target, skeleton);
  const double floor = FloorHeight(s), lowest = FloorHeight(t);
  if (lowest < floor - 0.03)
    return NotApplicable(family, absl::StrFormat("a foot would go %.0f cm through the floor", 100 * (floor - lowest)));
  return absl::OkStatus();
}

}  // namespace motionedit::data::ops
