#pragma once
// 3x3 rotation matrices for animated colliders: Euler angles in degrees (applied about x, then y,
// then z, fixed axes: R = Rz Ry Rx) and the rotation vector (axis * angle) of a relative rotation.
#include <algorithm>
#include <cmath>

#include "core/vec.h"

namespace molten {

struct Rot3 {
  double m[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< row-major
};

inline Vec3 apply(const Rot3& r, const Vec3& v) {
  return Vec3{{r.m[0] * v[0] + r.m[1] * v[1] + r.m[2] * v[2], r.m[3] * v[0] + r.m[4] * v[1] + r.m[5] * v[2],
               r.m[6] * v[0] + r.m[7] * v[1] + r.m[8] * v[2]}};
}
/// R^T v (the inverse rotation).
inline Vec3 applyTransposed(const Rot3& r, const Vec3& v) {
  return Vec3{{r.m[0] * v[0] + r.m[3] * v[1] + r.m[6] * v[2], r.m[1] * v[0] + r.m[4] * v[1] + r.m[7] * v[2],
               r.m[2] * v[0] + r.m[5] * v[1] + r.m[8] * v[2]}};
}
inline Rot3 multiply(const Rot3& a, const Rot3& b) {
  Rot3 c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c.m[3 * i + j] = a.m[3 * i] * b.m[j] + a.m[3 * i + 1] * b.m[3 + j] + a.m[3 * i + 2] * b.m[6 + j];
  return c;
}
inline Rot3 transposed(const Rot3& a) {
  Rot3 t;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t.m[3 * i + j] = a.m[3 * j + i];
  return t;
}

/// R = Rz(c) Ry(b) Rx(a) for degrees (a, b, c).
inline Rot3 rotationFromEulerDegrees(const Vec3& degrees) {
  constexpr double kRad = 3.14159265358979323846 / 180.0;
  const double ca = std::cos(degrees[0] * kRad), sa = std::sin(degrees[0] * kRad);
  const double cb = std::cos(degrees[1] * kRad), sb = std::sin(degrees[1] * kRad);
  const double cc = std::cos(degrees[2] * kRad), sc = std::sin(degrees[2] * kRad);
  Rot3 rx, ry, rz;
  rx.m[4] = ca; rx.m[5] = -sa; rx.m[7] = sa; rx.m[8] = ca;
  ry.m[0] = cb; ry.m[2] = sb; ry.m[6] = -sb; ry.m[8] = cb;
  rz.m[0] = cc; rz.m[1] = -sc; rz.m[3] = sc; rz.m[4] = cc;
  return multiply(rz, multiply(ry, rx));
}

/// Axis * angle (radians) of a rotation (the matrix logarithm), for angular velocities.
inline Vec3 rotationVector(const Rot3& r) {
  const double c = std::clamp(0.5 * (r.m[0] + r.m[4] + r.m[8] - 1.0), -1.0, 1.0);
  const double angle = std::acos(c);
  const Vec3 w{{r.m[7] - r.m[5], r.m[2] - r.m[6], r.m[3] - r.m[1]}};  // 2 sin(angle) axis
  const double s = std::sin(angle);
  if (s < 1e-9) return w * 0.5;  // small angles: w / 2 is axis * angle to first order
  return w * (0.5 * angle / s);
}

}  // namespace molten
