#include "geometry/mesh_roughness.h"

#include <algorithm>
#include "numerics/vec3.h"

#include <cmath>
#include <vector>

namespace capsule::geometry
{

namespace
{
/// r_i per node (0 for non-vertex nodes) and the mean edge length.
std::vector<double> second_differences(std::span<const double> x,
                                       std::span<const std::int32_t> tri,
                                       int nodes_per_triangle, double& edge, std::size_t& count)
{
  const std::size_t nt = tri.size() / nodes_per_triangle;
  const std::size_t nn = x.size() / 3;
  std::vector<std::vector<std::int32_t>> ring(nn);
  std::vector<double> n(3 * nn, 0.0);
  std::vector<char> vertex(nn, 0);
  double edge_sum = 0;
  std::size_t edges = 0;
  for (std::size_t e = 0; e < nt; ++e)
  {
    const std::int32_t* t = &tri[nodes_per_triangle * e];
    const numerics::Vec3 c = numerics::triangle_normal(x, t[0], t[1], t[2]);
    for (int v = 0; v < 3; ++v)
    {
      const std::int32_t i = t[v], j = t[(v + 1) % 3];
      vertex[i] = 1;
      for (int k = 0; k < 3; ++k)
        n[3 * i + k] += c[k];
      ring[i].push_back(j);
      ring[j].push_back(i);
      double d2 = 0;
      for (int k = 0; k < 3; ++k)
        d2 += (x[3 * i + k] - x[3 * j + k]) * (x[3 * i + k] - x[3 * j + k]);
      edge_sum += std::sqrt(d2); // every edge twice (once from each triangle)
      ++edges;
    }
  }
  std::vector<double> h(nn, 0.0);
  for (std::size_t i = 0; i < nn; ++i)
  {
    if (!vertex[i])
      continue;
    auto& r = ring[i];
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    double m[3] = {0, 0, 0};
    for (auto j : r)
      for (int k = 0; k < 3; ++k)
        m[k] += x[3 * j + k] / r.size();
    const double nl = std::sqrt(n[3 * i] * n[3 * i] + n[3 * i + 1] * n[3 * i + 1]
                                + n[3 * i + 2] * n[3 * i + 2]);
    for (int k = 0; k < 3; ++k)
      h[i] += (m[k] - x[3 * i + k]) * n[3 * i + k] / nl;
  }
  std::vector<double> r(nn, 0.0);
  count = 0;
  for (std::size_t i = 0; i < nn; ++i)
  {
    if (!vertex[i])
      continue;
    double hm = 0;
    for (auto j : ring[i])
      hm += h[j] / ring[i].size();
    r[i] = h[i] - hm;
    ++count;
  }
  edge = edges ? edge_sum / edges : 1.0;
  return r;
}
} // namespace

double mesh_roughness(std::span<const double> x, std::span<const std::int32_t> tri,
                      int nodes_per_triangle)
{
  double edge = 1;
  std::size_t count = 0;
  const auto r = second_differences(x, tri, nodes_per_triangle, edge, count);
  double s2 = 0;
  for (double v : r)
    s2 += v * v;
  return count ? std::sqrt(s2 / count) / edge : 0.0;
}

double mesh_roughness_excess(std::span<const double> x, std::span<const double> x_smooth,
                             std::span<const std::int32_t> tri, int nodes_per_triangle)
{
  double edge = 1, e2 = 1;
  std::size_t count = 0, c2 = 0;
  const auto r = second_differences(x, tri, nodes_per_triangle, edge, count);
  const auto rs = second_differences(x_smooth, tri, nodes_per_triangle, e2, c2);
  double s2 = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    s2 += (r[i] - rs[i]) * (r[i] - rs[i]);
  return count ? std::sqrt(s2 / count) / edge : 0.0;
}

std::vector<double> project_on_ellipsoid(std::span<const double> x, const double* c,
                                         const double* a, double theta)
{
  std::vector<double> p(x.size());
  const double ct = std::cos(theta), st = std::sin(theta);
  for (std::size_t i = 0; i < x.size() / 3; ++i)
  {
    const double dx = x[3 * i] - c[0], dy = x[3 * i + 1] - c[1], dz = x[3 * i + 2] - c[2];
    const double u = ct * dx + st * dy, v = -st * dx + ct * dy; // ellipsoid axes
    const double q = u * u / (a[0] * a[0]) + v * v / (a[1] * a[1]) + dz * dz / (a[2] * a[2]);
    const double s = q > 0 ? 1 / std::sqrt(q) : 1.0;
    p[3 * i] = c[0] + s * dx, p[3 * i + 1] = c[1] + s * dy, p[3 * i + 2] = c[2] + s * dz;
  }
  return p;
}

} // namespace capsule::geometry
