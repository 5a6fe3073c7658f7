#include "model/motion/features.h"

#include <cmath>

#include "absl/strings/str_format.h"
#include "model/motion/kinematics.h"

namespace motionedit::motion {
namespace {

constexpr double kHalfPi = 1.57079632679489661923;

// Heading-free part of a root rotation: R_z(-heading) * R.
Mat3 RemoveHeading(const Mat3& r, double heading) { return RotZ(-heading) * r; }

void Put6D(const Mat3& r, float* dst) {
  const auto six = MatrixTo6D(r);
  for (int k = 0; k < 6; ++k) dst[k] = static_cast<float>(six[k]);
}

absl::StatusOr<Mat3> Read6D(const float* src, int frame, const char* slice) {
  double six[6];
  for (int k = 0; k < 6; ++k) six[k] = src[k];
  auto r = SixDToMatrix(six);
  if (!r.ok())
    return absl::InvalidArgumentError(
        absl::StrFormat("features frame %d, %s: %s", frame, slice, r.status().message()));
  return r;
}

// Wraps an angle to (-pi, pi].
double WrapAngle(double a) { return std::remainder(a, 2.0 * 3.14159265358979323846); }

}  // namespace

double HeadingOf(const Mat3& r) {
  // The body's forward axis (+z in the body frame) in the world, projected on
  // the ground plane. Upright with R = Rx(+90 deg) faces world -y: heading 0.
  Vec3 f{r.m[0][2], r.m[1][2], r.m[2][2]};
  if (f.x * f.x + f.y * f.y < 1e-12) {
    // Forward is vertical (lying on the back or the front): use the body's up
    // axis (+y in the body frame), which then points along the ground.
    f = {r.m[0][1], r.m[1][1], r.m[2][1]};
    if (r.m[2][2] > 0) f = f * -1.0;  // keep the same sense as a bent-over body
  }
  return WrapAngle(std::atan2(f.y, f.x) + kHalfPi);
}

Placement PlacementOf(const Motion& motion) {
  Placement p;
  if (motion.num_frames <= 0) return p;
  p.heading = HeadingOf(AxisAngleToMatrix(motion.Rotation(0, 0)));
  const Vec3 t = motion.Translation(0);
  p.x = t.x;
  p.y = t.y;
  return p;
}

absl::Status ValidateFeatures(const Features& f) {
  if (!std::isfinite(f.fps) || f.fps <= 0)
    return absl::InvalidArgumentError(absl::StrFormat("features frame rate must be > 0, got %g", f.fps));
  if (f.num_frames <= 0)
    return absl::InvalidArgumentError(absl::StrFormat("features have %d frames; need at least 1", f.num_frames));
  const size_t want = static_cast<size_t>(f.num_frames) * kFeatureDims;
  if (f.data.size() != want)
    return absl::InvalidArgumentError(absl::StrFormat(
        "features have %d values; expected %d frames x 207 = %d", f.data.size(), f.num_frames, want));
  for (size_t i = 0; i < f.data.size(); ++i)
    if (!std::isfinite(f.data[i]))
      return absl::InvalidArgumentError(absl::StrFormat(
          "features have a non-finite value at frame %d, dimension %d", i / kFeatureDims,
          i % kFeatureDims));
  return absl::OkStatus();
}

absl::StatusOr<Features> EncodeFeatures(const Motion& motion, const Skeleton& skeleton) {
  if (absl::Status s = ValidateMotion(motion); !s.ok()) return s;
  Features out;
  out.fps = motion.fps;
  out.num_frames = motion.num_frames;
  out.data.assign(static_cast<size_t>(motion.num_frames) * kFeatureDims, 0.0f);

  double prev_heading = 0;
  Vec3 prev_trans;
  for (int f = 0; f < motion.num_frames; ++f) {
    float* dst = out.Frame(f);
    const double* pose = &motion.poses[static_cast<size_t>(f) * kPoseDims];
    const Mat3 root = AxisAngleToMatrix(motion.Rotation(f, 0));
    const double heading = HeadingOf(root);
    const Vec3 trans = motion.Translation(f);

    // [0:3] translation delta in the previous frame's heading frame; frame 0
    // holds (0, 0, height) (a virtual previous frame at floor level).
    Vec3 delta = f == 0 ? Vec3{0, 0, trans.z} : RotZ(-prev_heading) * (trans - prev_trans);
    dst[kTransDeltaOffset + 0] = static_cast<float>(delta.x);
    dst[kTransDeltaOffset + 1] = static_cast<float>(delta.y);
    dst[kTransDeltaOffset + 2] = static_cast<float>(delta.z);
    // [3:9] root orientation with the heading removed.
    Put6D(RemoveHeading(root, heading), dst + kRootTiltOffset);
    // [9:15] heading change from the previous frame (identity at frame 0).
    Put6D(RotZ(f == 0 ? 0.0 : WrapAngle(heading - prev_heading)), dst + kHeadingDeltaOffset);
    // [15:141] local rotations of joints 1..21.
    for (int j = 1; j < kNumJoints; ++j)
      Put6D(AxisAngleToMatrix({pose[3 * j], pose[3 * j + 1], pose[3 * j + 2]}),
            dst + RotationChannel(j, 0));
    // [141:207] joint positions relative to the pelvis, heading removed.
    const FramePose fp = ForwardKinematicsFrame(skeleton, pose, trans);
    const Mat3 unhead = RotZ(-heading);
    for (int j = 0; j < kNumJoints; ++j) {
      const Vec3 rel = unhead * (fp.position[j] - fp.position[0]);
      dst[kJointPosOffset + 3 * j + 0] = static_cast<float>(rel.x);
      dst[kJointPosOffset + 3 * j + 1] = static_cast<float>(rel.y);
      dst[kJointPosOffset + 3 * j + 2] = static_cast<float>(rel.z);
    }
    prev_heading = heading;
    prev_trans = trans;
  }
  return out;
}

absl::StatusOr<Motion> DecodeFeatures(const Features& features, const Placement& placement) {
  if (absl::Status s = ValidateFeatures(features); !s.ok()) return s;
  Motion m = Motion::Zeros(features.num_frames, features.fps);
  double heading = placement.heading;
  Vec3 trans;
  for (int f = 0; f < features.num_frames; ++f) {
    const float* src = features.Frame(f);
    auto dh = Read6D(src + kHeadingDeltaOffset, f, "heading change [9:15]");
    if (!dh.ok()) return dh.status();
    const Vec3 delta{src[0], src[1], src[2]};
    if (f == 0) {
      trans = {placement.x, placement.y, delta.z};
    } else {
      trans = trans + RotZ(heading) * delta;  // delta is in the previous heading frame
      heading += std::atan2(dh->m[1][0], dh->m[0][0]);
    }
    auto tilt = Read6D(src + kRootTiltOffset, f, "root orientation [3:9]");
    if (!tilt.ok()) return tilt.status();
    m.SetRotation(f, 0, MatrixToAxisAngle(RotZ(heading) * *tilt));
    m.SetTranslation(f, trans);
    for (int j = 1; j < kNumJoints; ++j) {
      auto r = Read6D(src + RotationChannel(j, 0), f, kJointNames[j]);
      if (!r.ok()) return r.status();
      m.SetRotation(f, j, MatrixToAxisAngle(*r));
    }
  }
  return m;
}

std::string FeatureDimName(int dim) {
  static const char* const kAxes[] = {"x", "y", "z"};
  if (dim < 0 || dim >= kFeatureDims) return absl::StrFormat("dimension %d (out of range)", dim);
  if (dim < kRootTiltOffset) return absl::StrFormat("translation delta %s", kAxes[dim - kTransDeltaOffset]);
  if (dim < kHeadingDeltaOffset) return absl::StrFormat("root tilt 6D[%d]", dim - kRootTiltOffset);
  if (dim < kLocalRotOffset) return absl::StrFormat("heading change 6D[%d]", dim - kHeadingDeltaOffset);
  if (dim < kJointPosOffset) {
    const int k = dim - kLocalRotOffset;
    return absl::StrFormat("%s rotation 6D[%d]", kJointNames[k / 6 + 1], k % 6);
  }
  const int k = dim - kJointPosOffset;
  return absl::StrFormat("%s position %s", kJointNames[k / 3], kAxes[k % 3]);
}

}  // namespace motionedit::motion
