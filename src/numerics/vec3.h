// 3-vectors as std::array<double, 3>: the few operations mesh, geometry, fluid and wall
// share (one definition of each, issue 19).
#pragma once

#include <array>
#include <cmath>

namespace capsule::numerics
{

using Vec3 = std::array<double, 3>;

/// a - b.
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

/// a . b.
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// |a|.
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

/// a x b.
inline Vec3 cross(const Vec3& a, const Vec3& b)
{
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

/// a / |a|.
inline Vec3 normalized(const Vec3& a)
{
  const double l = norm(a);
  return {a[0] / l, a[1] / l, a[2] / l};
}

/// Node @p i of a flat array of positions (3 per node).
template <class Positions, class Index>
inline Vec3 point(const Positions& x, Index i)
{
  return {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
}

/// (b - a) x (c - a) for the nodes @p a, @p b, @p c of @p x: twice the area times the
/// unit normal of the flat triangle a, b, c (counter-clockwise = outward).
template <class Positions, class Index>
inline Vec3 triangle_normal(const Positions& x, Index a, Index b, Index c)
{
  Vec3 e1, e2;
  for (int d = 0; d < 3; ++d)
    e1[d] = x[3 * b + d] - x[3 * a + d], e2[d] = x[3 * c + d] - x[3 * a + d];
  return cross(e1, e2);
}

} // namespace capsule::numerics
