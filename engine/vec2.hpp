#pragma once
// Small 2D vector helpers on top of Eigen.
#include <Eigen/Core>
#include <cmath>

namespace granbend {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

inline constexpr double kPi = 3.14159265358979323846;

// z-component of the 2D cross product a x b.
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
// omega e3 x r, for a rotation rate omega about the out-of-plane axis.
inline Vec2 cross(double omega, const Vec2& r) { return {-omega * r.y(), omega * r.x()}; }
// The tangent t = e3 x n (n rotated by +90 degrees).
inline Vec2 perp(const Vec2& n) { return {-n.y(), n.x()}; }
inline Vec2 rotate(const Vec2& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}
// Angle wrapped into [0, 2 pi).
inline double wrap_angle(double a) {
  a = std::fmod(a, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a >= 2.0 * kPi ? 0.0 : a;  // a tiny negative a rounds up to 2 pi
}

}  // namespace granbend
