#include "model/motion/rotation.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"

namespace motionedit::motion {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double Vec3::Norm() const { return std::sqrt(x * x + y * y + z * z); }

Mat3 Mat3::operator*(const Mat3& o) const {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.m[i][j] = m[i][0] * o.m[0][j] + m[i][1] * o.m[1][j] + m[i][2] * o.m[2][j];
  return r;
}

Vec3 Mat3::operator*(const Vec3& v) const {
  return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
          m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
          m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

Mat3 Mat3::Transpose() const {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = m[j][i];
  return r;
}

double Mat3::MaxAbsDiff(const Mat3& o) const {
  double d = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) d = std::max(d, std::abs(m[i][j] - o.m[i][j]));
  return d;
}

Mat3 AxisAngleToMatrix(const Vec3& aa) {
  const double theta2 = aa.Dot(aa);
  const double theta = std::sqrt(theta2);
  // Rodrigues: R = I + a K + b K^2 with a = sin(t)/t, b = (1-cos(t))/t^2.
  double a, b;
  if (theta < 1e-4) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  const double x = aa.x, y = aa.y, z = aa.z;
  Mat3 r;
  r.m = {{{1 - b * (y * y + z * z), -a * z + b * x * y, a * y + b * x * z},
          {a * z + b * x * y, 1 - b * (x * x + z * z), -a * x + b * y * z},
          {-a * y + b * x * z, a * x + b * y * z, 1 - b * (x * x + y * y)}}};
  return r;
}

Vec3 MatrixToAxisAngle(const Mat3& r) {
  // Via the quaternion, which is well conditioned everywhere (Shepperd's method).
  return QuatToAxisAngle(MatrixToQuat(r));
}

std::array<double, 6> MatrixTo6D(const Mat3& r) {
  return {r.m[0][0], r.m[0][1], r.m[0][2], r.m[1][0], r.m[1][1], r.m[1][2]};
}

absl::StatusOr<Mat3> SixDToMatrix(const double* six) {
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(six[i]))
      return absl::InvalidArgumentError(
          absl::StrFormat("6D rotation has a non-finite value at index %d", i));
  }
  Vec3 a{six[0], six[1], six[2]};
  Vec3 b{six[3], six[4], six[5]};
  const double na = a.Norm();
  if (na < 1e-8)
    return absl::InvalidArgumentError("6D rotation has a zero first row");
  Vec3 r0 = a * (1.0 / na);
  Vec3 r1 = b - r0 * r0.Dot(b);
  const double n1 = r1.Norm();
  if (n1 < 1e-8)
    return absl::InvalidArgumentError(
        "6D rotation rows are zero or parallel; cannot orthonormalise");
  r1 = r1 * (1.0 / n1);
  Vec3 r2 = r0.Cross(r1);
  Mat3 r;
  r.m = {{{r0.x, r0.y, r0.z}, {r1.x, r1.y, r1.z}, {r2.x, r2.y, r2.z}}};
  return r;
}

Quat AxisAngleToQuat(const Vec3& aa) {
  const double theta = aa.Norm();
  const double half = 0.5 * theta;
  // sin(half)/theta, series near 0.
  const double k = theta < 1e-6 ? 0.5 - theta * theta / 48.0 : std::sin(half) / theta;
  return {std::cos(half), aa.x * k, aa.y * k, aa.z * k};
}

Vec3 QuatToAxisAngle(const Quat& qin) {
  Quat q = qin;
  if (q.w < 0) q = {-q.w, -q.x, -q.y, -q.z};  // angle in [0, pi]
  const double s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  // angle = 2 atan2(s, w); axis-angle = axis * angle = (v / s) * angle.
  double k;
  if (s < 1e-8) {
    k = 2.0 / q.w;  // atan2(s,w)/s -> 1/w
  } else {
    k = 2.0 * std::atan2(s, q.w) / s;
  }
  return {q.x * k, q.y * k, q.z * k};
}

Mat3 QuatToMatrix(const Quat& q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  Mat3 r;
  r.m = {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
  return r;
}

Quat MatrixToQuat(const Mat3& r) {
  const auto& m = r.m;
  const double tr = m[0][0] + m[1][1] + m[2][2];
  Quat q;
  if (tr > 0) {
    const double s = std::sqrt(tr + 1.0) * 2;
    q = {0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s,
         (m[1][0] - m[0][1]) / s};
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const double s = std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2;
    q = {(m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s,
         (m[0][2] + m[2][0]) / s};
  } else if (m[1][1] > m[2][2]) {
    const double s = std::sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2;
    q = {(m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s,
         (m[1][2] + m[2][1]) / s};
  } else {
    const double s = std::sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2;
    q = {(m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s,
         (m[1][2] + m[2][1]) / s, 0.25 * s};
  }
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  q = {q.w / n, q.x / n, q.y / n, q.z / n};
  if (q.w < 0) q = {-q.w, -q.x, -q.y, -q.z};
  return q;
}

Quat QuatMul(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

absl::Status ValidateUnitQuat(const Quat& q, double tolerance) {
  if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) ||
      !std::isfinite(q.z))
    return absl::InvalidArgumentError("quaternion has a non-finite component");
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (std::abs(n - 1.0) > tolerance)
    return absl::InvalidArgumentError(
        absl::StrFormat("quaternion is not unit length (norm %.6g)", n));
  return absl::OkStatus();
}

Quat Slerp(const Quat& a, const Quat& bin, double t) {
  Quat b = bin;
  double d = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (d < 0) {  // shorter arc
    b = {-b.w, -b.x, -b.y, -b.z};
    d = -d;
  }
  double wa, wb;
  if (d > 0.9995) {  // nearly identical: normalised lerp
    wa = 1 - t;
    wb = t;
  } else {
    const double theta = std::acos(std::min(1.0, d));
    const double s = std::sin(theta);
    wa = std::sin((1 - t) * theta) / s;
    wb = std::sin(t * theta) / s;
  }
  Quat q{wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y,
         wa * a.z + wb * b.z};
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

Mat3 RotZ(double a) {
  Mat3 r;
  const double c = std::cos(a), s = std::sin(a);
  r.m = {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
  return r;
}

Mat3 RotX(double a) {
  Mat3 r;
  const double c = std::cos(a), s = std::sin(a);
  r.m = {{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
  return r;
}

Mat3 RotY(double a) {
  Mat3 r;
  const double c = std::cos(a), s = std::sin(a);
  r.m = {{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
  return r;
}

double RotationAngleBetween(const Mat3& a, const Mat3& b) {
  const Quat q = MatrixToQuat(a.Transpose() * b);
  const double s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  return 2.0 * std::atan2(s, std::abs(q.w));
}

}  // namespace motionedit::motion
