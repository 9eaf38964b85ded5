// Shared pieces of the Stokeslet kernels (P1 and P2): the vectorized far-rule sum over
// source points and the cell list that finds the near elements. Internal to src/fluid.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "numerics/vec3.h"

namespace capsule::fluid
{

/// Small 3-vector helpers and the Stokeslet applied at one point, shared by the P1 and
/// P2 kernels.
namespace point_kernel
{
using numerics::cross;
using numerics::dot;
using numerics::norm;
using numerics::sub;
using numerics::Vec3;

/// Add w * G(r) . f to acc, G = I/|r| + r r /|r|^3.
inline void add_stokeslet(const Vec3& r, const Vec3& f, double w, Vec3& acc)
{
  double r2 = dot(r, r), ir = 1.0 / std::sqrt(r2), rf = dot(r, f) * ir * ir * ir;
  for (int d = 0; d < 3; ++d)
    acc[d] += w * (f[d] * ir + r[d] * rf);
}
} // namespace point_kernel

/// out = sum_j G(x - y_j) . f_j over the source points j (structure of arrays), with
/// G = I/|r| + r r/|r|^3, skipping points at distance 0.
void far_sum(double xi, double yi, double zi, const double* px, const double* py,
             const double* pz, const double* gx, const double* gy, const double* gz,
             std::size_t np, double* out);

/// The double layer's far sum at x over the source points j (structure of arrays), with
/// r = y_j - x, weighted normals w n_j and velocities u_j, skipping points at distance 0:
/// out[0..2] = sum (r.u_j)(r.wn_j) r/|r|^5 and out[3..8] = the symmetric
/// sum (r.wn_j) r r^T/|r|^5 as (xx, xy, xz, yy, yz, zz).
void far_stresslet_sum(double xi, double yi, double zi, const double* px, const double* py,
                       const double* pz, const double* nx, const double* ny, const double* nz,
                       const double* ux, const double* uy, const double* uz, std::size_t np,
                       double* out);

/// out[0..2] of far_stresslet_sum alone, sum (r.u_j)(r.wn_j) r/|r|^5, with the same
/// operations in the same order (bit for bit the same values): the moment out[3..8]
/// depends on the geometry only, so an operator applied to many u computes it once.
void far_stresslet_velocity_sum(double xi, double yi, double zi, const double* px,
                                const double* py, const double* pz, const double* nx,
                                const double* ny, const double* nz, const double* ux,
                                const double* uy, const double* uz, std::size_t np,
                                double* out);

/// out[a] = sum_j r_a (r . S_j r)/|r|^5 with r = y_j - x and S_j symmetric, given as
/// @p S[0..5] = (xx, xy, xz, yy, yz, zz) arrays, skipping points at distance 0: the double
/// layer's velocity sum with S_j = sym(u_j wn_j^T) (the treecode's proxies carry S).
void far_symmetric_stresslet_sum(double xi, double yi, double zi, const double* px,
                                 const double* py, const double* pz, const double* const* S,
                                 std::size_t np, double* out);

/// out[0..5] = sum_j (r . n_j) r r^T/|r|^5, r = y_j - x, as (xx, xy, xz, yy, yz, zz),
/// skipping points at distance 0: the double layer's moment (far_stresslet_sum's out[3..8]).
void far_stresslet_moment_sum(double xi, double yi, double zi, const double* px,
                              const double* py, const double* pz, const double* nx,
                              const double* ny, const double* nz, std::size_t np, double* out);

/// Uniform grid of cell size >= h over points (px, py, pz): the items of the 27 cells
/// around a point include every item closer than h.
struct CellList
{
  double x0[3], h;
  int n[3];
  std::vector<std::int32_t> start, items;

  CellList(const std::vector<double>& px, const std::vector<double>& py,
           const std::vector<double>& pz, double hmin)
  {
    const std::vector<double>* p[3] = {&px, &py, &pz};
    double ext = 0, lo[3], hi[3];
    for (int d = 0; d < 3; ++d)
    {
      auto [a, b] = std::minmax_element(p[d]->begin(), p[d]->end());
      lo[d] = *a, hi[d] = *b;
      ext = std::max(ext, hi[d] - lo[d]);
    }
    h = std::max({hmin, ext / 64, 1e-300});
    for (int d = 0; d < 3; ++d)
    {
      x0[d] = lo[d];
      n[d] = std::max(1, static_cast<int>((hi[d] - lo[d]) / h) + 1);
    }
    const std::size_t m = px.size(), nc = std::size_t(n[0]) * n[1] * n[2];
    std::vector<std::int32_t> cell(m);
    start.assign(nc + 1, 0);
    for (std::size_t e = 0; e < m; ++e)
    {
      cell[e] = index(coord(px[e], 0), coord(py[e], 1), coord(pz[e], 2));
      ++start[cell[e] + 1];
    }
    for (std::size_t c = 0; c < nc; ++c)
      start[c + 1] += start[c];
    items.resize(m);
    std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t e = 0; e < m; ++e)
      items[fill[cell[e]]++] = static_cast<std::int32_t>(e);
  }
  int coord(double v, int d) const
  {
    return std::clamp(static_cast<int>(std::floor((v - x0[d]) / h)), 0, n[d] - 1);
  }
  std::int32_t index(int i, int j, int k) const { return (k * n[1] + j) * n[0] + i; }

  /// Call f(item) for the items in the cells around (x, y, z).
  template <typename F>
  void around(double x, double y, double z, F&& f) const
  {
    const int c[3] = {coord(x, 0), coord(y, 1), coord(z, 2)};
    for (int k = std::max(0, c[2] - 1); k <= std::min(n[2] - 1, c[2] + 1); ++k)
      for (int j = std::max(0, c[1] - 1); j <= std::min(n[1] - 1, c[1] + 1); ++j)
        for (int i = std::max(0, c[0] - 1); i <= std::min(n[0] - 1, c[0] + 1); ++i)
        {
          const auto cc = index(i, j, k);
          for (auto s = start[cc]; s < start[cc + 1]; ++s)
            f(items[s]);
        }
  }
};

} // namespace capsule::fluid
