#include "driver/contact_load.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace capsule::driver
{
namespace
{
/// Nodes of a surface and their lumped areas (a third of each incident triangle's).
struct SurfaceNodes
{
  std::vector<std::int32_t> nodes;
  std::vector<double> area; // per node of x (0 off the surface)
  double lo[3], hi[3];
};

SurfaceNodes surface_nodes(std::span<const double> x, std::span<const std::int32_t> tri,
                           std::vector<double>& area)
{
  SurfaceNodes s;
  std::fill(area.begin(), area.end(), 0.0);
  for (std::size_t e = 0; e + 3 <= tri.size(); e += 3)
  {
    const double* a = &x[3 * tri[e]];
    const double* b = &x[3 * tri[e + 1]];
    const double* c = &x[3 * tri[e + 2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double A = 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; ++k)
      area[tri[e + k]] += A / 3;
  }
  for (int d = 0; d < 3; ++d)
    s.lo[d] = std::numeric_limits<double>::infinity(), s.hi[d] = -s.lo[d];
  for (std::size_t i = 0; i < area.size(); ++i)
    if (area[i] > 0)
    {
      s.nodes.push_back(static_cast<std::int32_t>(i));
      for (int d = 0; d < 3; ++d)
        s.lo[d] = std::min(s.lo[d], x[3 * i + d]), s.hi[d] = std::max(s.hi[d], x[3 * i + d]);
    }
  s.area = area;
  return s;
}
} // namespace

std::size_t ContactLoad::add(std::span<const double> x, std::span<double> q) const
{
  if (!(range > 0) || !(strength > 0))
    return 0;
  std::size_t pairs = 0;
  std::vector<double> scratch(x.size() / 3);
  std::vector<SurfaceNodes> s;
  for (const auto& tri : surfaces)
    s.push_back(surface_nodes(x, tri, scratch));
  const double r2 = range * range;
  for (std::size_t a = 0; a < s.size(); ++a)
    for (std::size_t b = a + 1; b < s.size(); ++b)
      for (auto i : s[a].nodes)
      {
        // Only nodes within range of the other surface's bounding box can have a partner.
        bool near = true;
        for (int d = 0; d < 3; ++d)
          near = near && x[3 * i + d] >= s[b].lo[d] - range && x[3 * i + d] <= s[b].hi[d] + range;
        if (!near)
          continue;
        for (auto j : s[b].nodes)
        {
          const double e[3] = {x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1], x[3 * i + 2] - x[3 * j + 2]};
          const double d2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
          if (d2 >= r2 || d2 == 0)
            continue;
          const double dist = std::sqrt(d2), w = 1 - dist / range;
          // F_ij = kappa w^2 A_i A_j / d0^2 along e pushes i away from j, and -F_ij pushes
          // j. q is Eq. 14's load, minus the force the wall exerts on the fluid
          // (v = -1/(8 pi mu) int G q), so a push along e on i is q_i -= F_ij / A_i.
          const double fi = strength * w * w * s[b].area[j] / r2 / dist;
          const double fj = strength * w * w * s[a].area[i] / r2 / dist;
          for (int d = 0; d < 3; ++d)
            q[3 * i + d] -= fi * e[d], q[3 * j + d] += fj * e[d];
          ++pairs;
        }
      }
  if (wall)
    for (const auto& sn : s)
      for (auto i : sn.nodes)
      {
        const double h = x[3 * i + wall->normal_axis] - wall->position;
        if (h >= range)
          continue;
        const double w = 1 - std::max(h, 0.0) / range;
        q[3 * i + wall->normal_axis] -= strength * w * w; // a push away from the wall
        ++pairs;
      }
  return pairs;
}

} // namespace capsule::driver
