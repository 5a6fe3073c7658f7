#include "model/data/ops/posed.h"

#include <algorithm>
#include <cmath>

namespace motionedit::data::ops {

using motion::Mat3;
using motion::Quat;
using motion::Vec3;

void PosedMotion::Refresh() {
  frames.resize(motion.num_frames);
  for (int f = 0; f < motion.num_frames; ++f)
    frames[f] = motion::ForwardKinematicsFrame(*skeleton, &motion.poses[static_cast<size_t>(f) * motion::kPoseDims],
                                               motion.Translation(f));
}

Vec3 Normalized(const Vec3& v) {
  const double n = v.Norm();
  return n > 1e-12 ? v * (1.0 / n) : Vec3{0, 0, 0};
}

Mat3 AxisRotation(const Vec3& axis, double angle) { return motion::AxisAngleToMatrix(Normalized(axis) * angle); }

double AngleBetween(const Vec3& a, const Vec3& b) {
  return std::atan2(a.Cross(b).Norm(), a.Dot(b));
}

Mat3 RotationBetween(const Vec3& a, const Vec3& b) {
  const Vec3 axis = a.Cross(b);
  const double angle = AngleBetween(a, b);
  if (axis.Norm() < 1e-9) {
    if (angle < 1.0) return Mat3::Identity();
    // Opposite: any axis perpendicular to a.
    Vec3 p = std::abs(a.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    return AxisRotation(a.Cross(p), M_PI);
  }
  return AxisRotation(axis, angle);
}

void SetWorldRotation(motion::Motion& m, int frame, int joint, const Mat3& parent_world, const Mat3& world) {
  m.SetRotation(frame, joint, motion::MatrixToAxisAngle(parent_world.Transpose() * world));
}

void RotateJointInWorld(motion::Motion& m, const motion::FramePose& pose, int frame, int joint,
                        const Mat3& world_delta) {
  const int parent = motion::kJointParents[joint];
  const Mat3 world = world_delta * pose.rotation[joint];
  SetWorldRotation(m, frame, joint, parent < 0 ? Mat3::Identity() : pose.rotation[parent], world);
}

Quat QuatConj(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }

Quat MeanRotation(const motion::Motion& m, int joint, int from, int to) {
  Quat first = motion::AxisAngleToQuat(m.Rotation(from, joint));
  double w = 0, x = 0, y = 0, z = 0;
  for (int f = from; f < to; ++f) {
    Quat q = motion::AxisAngleToQuat(m.Rotation(f, joint));
    if (q.w * first.w + q.x * first.x + q.y * first.y + q.z * first.z < 0) q = {-q.w, -q.x, -q.y, -q.z};
    w += q.w, x += q.x, y += q.y, z += q.z;
  }
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  if (n < 1e-12) return first;
  return {w / n, x / n, y / n, z / n};
}

Quat QuatPow(const Quat& q, double t) {
  const Vec3 aa = motion::QuatToAxisAngle(q);
  return motion::AxisAngleToQuat(aa * t);
}

double Smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

std::vector<double> WindowEnvelope(int n, int start, int end, int ramp) {
  std::vector<double> e(n, 0.0);
  for (int f = 0; f < n; ++f) {
    if (f < start || f >= end) continue;
    double v = 1.0;
    if (ramp > 0 && start > 0) v = std::min(v, Smoothstep((f - start + 1.0) / ramp));
    if (ramp > 0 && end < n) v = std::min(v, Smoothstep((end - f) / static_cast<double>(ramp)));
    e[f] = v;
  }
  return e;
}

double MeanGroundSpeed(const motion::Motion& m) {
  if (m.num_frames < 2) return 0;
  double len = 0;
  for (int f = 1; f < m.num_frames; ++f) {
    const Vec3 a = m.Translation(f - 1), b = m.Translation(f);
    len += std::hypot(b.x - a.x, b.y - a.y);
  }
  return len * m.fps / (m.num_frames - 1);
}

double ArmSpread(const PosedMotion& m) {
  const int n = m.num_frames();
  if (n == 0) return 0;
  double spread = 0;
  for (int side = 0; side < 2; ++side) {
    std::vector<motion::Vec3> rel(n);
    motion::Vec3 mean;
    for (int f = 0; f < n; ++f) {
      rel[f] = m.R(f, kSpine3).Transpose() * (m.P(f, Wrist(side)) - m.P(f, kSpine3));
      mean = mean + rel[f] * (1.0 / n);
    }
    for (int f = 0; f < n; ++f) spread += (rel[f] - mean).Norm() / (2.0 * n);
  }
  return spread;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(pos);
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - lo);
}

std::vector<double> WristHeights(const PosedMotion& m, int side) {
  std::vector<double> h(m.num_frames());
  for (int f = 0; f < m.num_frames(); ++f) h[f] = m.P(f, Wrist(side)).z - m.P(f, kPelvis).z;
  return h;
}

double WristRise(const PosedMotion& from, const PosedMotion& to, int side) {
  return Quantile(WristHeights(to, side), 0.75) - Quantile(WristHeights(from, side), 0.75);
}

}  // namespace motionedit::data::ops
