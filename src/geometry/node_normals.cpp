#include "geometry/node_normals.h"

#include "numerics/vec3.h"

#include <cmath>

namespace capsule::geometry
{

std::vector<double> node_normals(std::span<const double> x, std::span<const std::int32_t> tri,
                                 std::span<const PlaneNode> in_plane)
{
  std::vector<double> n(x.size(), 0.0);
  for (std::size_t e = 0; e < tri.size() / 3; ++e)
  {
    const auto* v = &tri[3 * e];
    const numerics::Vec3 c = numerics::triangle_normal(x, v[0], v[1], v[2]);
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d)
        n[3 * v[k] + d] += c[d];
  }
  for (const auto& p : in_plane)
    n[3 * p.node + p.axis] = 0;
  for (std::size_t i = 0; i < x.size() / 3; ++i)
  {
    double l = std::sqrt(n[3 * i] * n[3 * i] + n[3 * i + 1] * n[3 * i + 1]
                         + n[3 * i + 2] * n[3 * i + 2]);
    for (int d = 0; d < 3; ++d)
      n[3 * i + d] /= l;
  }
  return n;
}

} // namespace capsule::geometry
