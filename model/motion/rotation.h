// Rotation maths for the motion library: axis-angle, rotation matrices, the 6D
// representation (first two rows of the matrix), unit quaternions and slerp.
//
// All values are plain value types; every function is pure and thread-safe.
// Conversions are robust near angle 0 (series expansions) and near pi (the axis
// is recovered from the symmetric part of the matrix).
#ifndef MOTIONEDIT_MODEL_MOTION_ROTATION_H_
#define MOTIONEDIT_MODEL_MOTION_ROTATION_H_

#include <array>

#include "absl/status/statusor.h"

namespace motionedit::motion {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  double Dot(const Vec3& o) const { return x * o.x + y * o.y + z * o.z; }
  Vec3 Cross(const Vec3& o) const {
    return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x};
  }
  double Norm() const;
};

// Row-major 3x3 matrix; m[r][c].
struct Mat3 {
  std::array<std::array<double, 3>, 3> m{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  static Mat3 Identity() { return Mat3{}; }
  Mat3 operator*(const Mat3& o) const;
  Vec3 operator*(const Vec3& v) const;
  Mat3 Transpose() const;
  double MaxAbsDiff(const Mat3& o) const;
};

// Unit quaternion (w, x, y, z).
struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
};

// Axis-angle vector (direction = axis, length = angle in radians) <-> matrix.
Mat3 AxisAngleToMatrix(const Vec3& aa);
Vec3 MatrixToAxisAngle(const Mat3& r);

// 6D = the first two rows of the matrix, as 6 numbers (row 0, then row 1).
std::array<double, 6> MatrixTo6D(const Mat3& r);
// Gram-Schmidt on the two rows; the third row is their cross product. Fails when
// a row is (near) zero or the rows are (near) parallel, or a value is not finite.
absl::StatusOr<Mat3> SixDToMatrix(const double* six);

Quat AxisAngleToQuat(const Vec3& aa);
Vec3 QuatToAxisAngle(const Quat& q);
Mat3 QuatToMatrix(const Quat& q);
Quat MatrixToQuat(const Mat3& r);
Quat QuatMul(const Quat& a, const Quat& b);
// Checks that q is finite and of unit norm within `tolerance`.
absl::Status ValidateUnitQuat(const Quat& q, double tolerance = 1e-3);
// Spherical interpolation along the shorter arc; t in [0, 1].
Quat Slerp(const Quat& a, const Quat& b, double t);

// Rotation about the world z axis by `angle` radians.
Mat3 RotZ(double angle);
Mat3 RotX(double angle);
Mat3 RotY(double angle);

// Geodesic angle between two rotations, radians.
double RotationAngleBetween(const Mat3& a, const Mat3& b);

}  // namespace motionedit::motion

#endif  // MOTIONEDIT_MODEL_MOTION_ROTATION_H_
