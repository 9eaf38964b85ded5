#include "geometry/volume_flux.h"

#include "mesh/quadratic_triangle.h"
#include "numerics/quadrature.h"
#include "numerics/vec3.h"

namespace capsule::geometry
{

std::vector<double> volume_gradient(std::span<const double> x,
                                    std::span<const std::int32_t> triangles, int order)
{
  std::vector<double> N(x.size(), 0.0);
  if (order != 2)
  {
    for (std::size_t e = 0; e < triangles.size() / 3; ++e)
    {
      const auto c = numerics::triangle_normal(x, triangles[3 * e], triangles[3 * e + 1],
                                               triangles[3 * e + 2]);
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d)
          N[3 * triangles[3 * e + k] + d] += c[d] / 6; // (area vector) / 3
    }
    return N;
  }
  static const numerics::TriangleRule rule = numerics::collapsed_gauss(5);
  for (std::size_t e = 0; e < triangles.size() / 6; ++e)
  {
    const std::int32_t* v = &triangles[6 * e];
    for (std::size_t g = 0; g < rule.weights.size(); ++g)
    {
      double phi[6], ps[6], pt[6];
      mesh::p2_shape(rule.points[g][1], rule.points[g][2], phi, ps, pt);
      double ys[3] = {0, 0, 0}, yt[3] = {0, 0, 0};
      for (int k = 0; k < 6; ++k)
        for (int d = 0; d < 3; ++d)
          ys[d] += ps[k] * x[3 * v[k] + d], yt[d] += pt[k] * x[3 * v[k] + d];
      // n dS on the reference triangle of area 1/2
      const double w = 0.5 * rule.weights[g];
      const double ndS[3] = {w * (ys[1] * yt[2] - ys[2] * yt[1]),
                             w * (ys[2] * yt[0] - ys[0] * yt[2]),
                             w * (ys[0] * yt[1] - ys[1] * yt[0])};
      for (int k = 0; k < 6; ++k)
        for (int d = 0; d < 3; ++d)
          N[3 * v[k] + d] += phi[k] * ndS[d];
    }
  }
  return N;
}

void remove_volume_flux(std::span<const double> x, std::span<const std::int32_t> triangles,
                        int order, std::span<double> u)
{
  const std::vector<double> N = volume_gradient(x, triangles, order);
  double F = 0, NN = 0;
  for (std::size_t i = 0; i < N.size(); ++i)
    F += N[i] * u[i], NN += N[i] * N[i];
  if (NN > 0)
    for (std::size_t i = 0; i < N.size(); ++i)
      u[i] -= F / NN * N[i];
}

} // namespace capsule::geometry
