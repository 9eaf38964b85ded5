#include "geometry/node_normals.h"

#include <cmath>

namespace capsule::geometry
{

std::vector<double> node_normals(std::span<const double> x, std::span<const std::int32_t> tri)
{
  std::vector<double> n(x.size(), 0.0);
  for (std::size_t e = 0; e < tri.size() / 3; ++e)
  {
    const auto* v = &tri[3 * e];
    double a[3], b[3];
    for (int d = 0; d < 3; ++d)
    {
      a[d] = x[3 * v[1] + d] - x[3 * v[0] + d];
      b[d] = x[3 * v[2] + d] - x[3 * v[0] + d];
    }
    double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d)
        n[3 * v[k] + d] += c[d];
  }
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
