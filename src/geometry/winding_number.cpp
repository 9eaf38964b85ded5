#include "geometry/winding_number.h"

#include "mesh/element.h"

#include <cmath>

namespace capsule::geometry
{

double winding_number(std::span<const double> x, std::span<const std::int32_t> tri, int order,
                      const numerics::Vec3& p)
{
  const std::size_t npt = mesh::element(order).nodes_per_triangle;
  double omega = 0;
  for (std::size_t e = 0; e + npt <= tri.size(); e += npt)
  {
    numerics::Vec3 r[3];
    double n[3];
    for (int c = 0; c < 3; ++c)
    {
      for (int d = 0; d < 3; ++d)
        r[c][d] = x[3 * tri[e + c] + d] - p[d];
      n[c] = numerics::norm(r[c]);
    }
    // tan(Omega/2) = r0 . (r1 x r2) / (|r0||r1||r2| + (r0.r1)|r2| + (r0.r2)|r1| + (r1.r2)|r0|)
    const double num = numerics::dot(r[0], numerics::cross(r[1], r[2]));
    const double den = n[0] * n[1] * n[2] + numerics::dot(r[0], r[1]) * n[2]
                       + numerics::dot(r[0], r[2]) * n[1] + numerics::dot(r[1], r[2]) * n[0];
    omega += 2 * std::atan2(num, den);
  }
  return omega / (4 * M_PI);
}

} // namespace capsule::geometry
