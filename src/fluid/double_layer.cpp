#include "fluid/double_layer.h"

#include "fluid/point_sum.h"
#include "numerics/quadrature.h"
#include "numerics/vec3.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace capsule::fluid
{
namespace
{
using numerics::cross;
using numerics::dot;
using numerics::norm;
using numerics::sub;
using numerics::Vec3;

/// One flat triangle: corner positions p, corner velocities u, unit normal n, area.
struct Tri
{
  std::array<Vec3, 3> p, u;
  Vec3 n;
  double area;
  Vec3 at(const std::array<double, 3>& l, const std::array<Vec3, 3>& v) const
  {
    return {l[0] * v[0][0] + l[1] * v[1][0] + l[2] * v[2][0],
            l[0] * v[0][1] + l[1] * v[1][1] + l[2] * v[2][1],
            l[0] * v[0][2] + l[1] * v[1][2] + l[2] * v[2][2]};
  }
  Vec3 centroid() const
  {
    return {(p[0][0] + p[1][0] + p[2][0]) / 3, (p[0][1] + p[1][1] + p[2][1]) / 3,
            (p[0][2] + p[1][2] + p[2][2]) / 3};
  }
  double diameter() const
  {
    return std::max({norm(sub(p[1], p[0])), norm(sub(p[2], p[1])), norm(sub(p[0], p[2]))});
  }
};

/// Triangle with corners @p p and velocities @p u: its normal and area from p.
Tri make_tri(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& u)
{
  Tri t{p, u, {}, 0};
  const Vec3 c = cross(sub(p[1], p[0]), sub(p[2], p[0]));
  const double l = norm(c);
  t.area = 0.5 * l;
  t.n = l > 0 ? Vec3{c[0] / l, c[1] / l, c[2] / l} : Vec3{0, 0, 0};
  return t;
}

Tri gather(std::span<const double> x, std::span<const std::int32_t> tri,
           std::span<const double> u, std::size_t e)
{
  std::array<Vec3, 3> p, v;
  for (int k = 0; k < 3; ++k)
  {
    const auto i = tri[3 * e + k];
    p[k] = {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
    v[k] = {u[3 * i], u[3 * i + 1], u[3 * i + 2]};
  }
  return make_tri(p, v);
}

/// acc += w (u - u0) . T(y - x0) . n = -6 w ((u - u0) . r)(r . n) r / |r|^5, r = y - x0
/// (points at distance 0 skipped).
inline void add_stresslet(const Vec3& r, const Vec3& du, const Vec3& n, double w, Vec3& acc)
{
  const double r2 = dot(r, r);
  if (!(r2 > 0))
    return;
  const double ir2 = 1.0 / r2, ir5 = ir2 * ir2 * std::sqrt(ir2);
  const double c = -6 * w * dot(du, r) * dot(r, n) * ir5;
  for (int d = 0; d < 3; ++d)
    acc[d] += c * r[d];
}

/// Rule @p rule on triangle @p t for target x0 with velocity u0.
void rule_on(const Vec3& x0, const Vec3& u0, const Tri& t, const numerics::TriangleRule& rule,
             Vec3& acc)
{
  for (std::size_t k = 0; k < rule.weights.size(); ++k)
  {
    const Vec3 y = t.at(rule.points[k], t.p), uy = t.at(rule.points[k], t.u);
    add_stresslet(sub(y, x0), sub(uy, u0), t.n, rule.weights[k] * t.area, acc);
  }
}

/// Recursive split until every piece is far from the target (7 points per piece).
void near_rule(const Vec3& x0, const Vec3& u0, const Tri& t, double near_factor, int levels,
               Vec3& acc)
{
  if (levels == 0 || norm(sub(x0, t.centroid())) > near_factor * t.diameter())
  {
    rule_on(x0, u0, t, numerics::dunavant7(), acc);
    return;
  }
  auto mid = [](const Vec3& a, const Vec3& b)
  { return Vec3{(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2}; };
  const auto& p = t.p;
  const auto& u = t.u;
  const std::array<Vec3, 3> pm{mid(p[0], p[1]), mid(p[1], p[2]), mid(p[2], p[0])};
  const std::array<Vec3, 3> um{mid(u[0], u[1]), mid(u[1], u[2]), mid(u[2], u[0])};
  const std::array<std::array<Vec3, 3>, 4> kp{{{p[0], pm[0], pm[2]}, {pm[0], p[1], pm[1]},
                                               {pm[2], pm[1], p[2]}, {pm[0], pm[1], pm[2]}}};
  const std::array<std::array<Vec3, 3>, 4> ku{{{u[0], um[0], um[2]}, {um[0], u[1], um[1]},
                                               {um[2], um[1], u[2]}, {um[0], um[1], um[2]}}};
  for (int k = 0; k < 4; ++k)
  {
    Tri c = t;
    c.p = kp[k], c.u = ku[k], c.area = t.area / 4;
    near_rule(x0, u0, c, near_factor, levels - 1, acc);
  }
}

/// The accurate contribution of element e to target i: 0 on a triangle holding the
/// target (flat: (y - x_i) . n = 0), the split rule otherwise.
void accurate(const Vec3& x0, const Vec3& u0, const Tri& t, const std::int32_t* nodes,
              std::int32_t i, const StokesletOptions& opt, Vec3& acc)
{
  if (nodes[0] == i || nodes[1] == i || nodes[2] == i)
    return;
  near_rule(x0, u0, t, opt.near_factor, opt.max_levels, acc);
}

void check(std::span<const double> x, std::span<const std::int32_t> tri,
           std::span<const double> u, std::span<double> out, const StokesletOptions& opt)
{
  if (x.size() % 3 || tri.size() % 3 || u.size() != x.size() || out.size() != x.size())
    throw std::invalid_argument("double_layer_velocity: array sizes do not match");
  if (opt.far_rule == FarRule::vertex)
    throw std::invalid_argument("double_layer_velocity: the vertex rule has no double-layer "
                                "counterpart (it lumps loads, not a normal field); use "
                                "centroid, dunavant3, dunavant6 or dunavant7");
  if (!(opt.correction_factor >= 1.0))
    throw std::invalid_argument("double_layer_velocity: correction_factor must be >= 1");
}
} // namespace

void double_layer_reference(std::span<const double> x, std::span<const std::int32_t> tri,
                            std::span<const double> u, std::span<double> out,
                            const StokesletOptions& opt)
{
  check(x, tri, u, out, opt);
  const std::size_t nn = x.size() / 3, ne = tri.size() / 3;
  for (std::size_t i = 0; i < nn; ++i)
  {
    const Vec3 x0{x[3 * i], x[3 * i + 1], x[3 * i + 2]}, u0{u[3 * i], u[3 * i + 1], u[3 * i + 2]};
    Vec3 acc{0, 0, 0};
    for (std::size_t e = 0; e < ne; ++e)
      accurate(x0, u0, gather(x, tri, u, e), &tri[3 * e], static_cast<std::int32_t>(i), opt, acc);
    for (int d = 0; d < 3; ++d)
      out[3 * i + d] = acc[d] - 4 * M_PI * u0[d];
  }
}

void double_layer_velocity(std::span<const double> x, std::span<const std::int32_t> tri,
                           std::span<const double> u, std::span<double> out,
                           const StokesletOptions& opt)
{
  check(x, tri, u, out, opt);
  const std::size_t nn = x.size() / 3, ne = tri.size() / 3;
  const auto& qr = interior_rule(opt.far_rule);
  const std::size_t npe = qr.weights.size(), np = ne * npe;
  // Far-rule source points: position y, weighted normal w n, velocity u(y) (SoA).
  std::vector<double> yx(np), yy(np), yz(np), nx(np), ny(np), nz(np), ux(np), uy(np), uz(np);
  std::vector<double> cx(ne), cy(ne), cz(ne), diam(ne);
  double max_reach = 0;
  for (std::size_t e = 0; e < ne; ++e)
  {
    const Tri t = gather(x, tri, u, e);
    for (std::size_t k = 0; k < npe; ++k)
    {
      const std::size_t j = e * npe + k;
      const Vec3 y = t.at(qr.points[k], t.p), v = t.at(qr.points[k], t.u);
      const double w = qr.weights[k] * t.area;
      yx[j] = y[0], yy[j] = y[1], yz[j] = y[2];
      nx[j] = w * t.n[0], ny[j] = w * t.n[1], nz[j] = w * t.n[2];
      ux[j] = v[0], uy[j] = v[1], uz[j] = v[2];
    }
    const Vec3 c = t.centroid();
    cx[e] = c[0], cy[e] = c[1], cz[e] = c[2];
    diam[e] = t.diameter();
    max_reach = std::max(max_reach, opt.correction_factor * diam[e]);
  }
  const CellList cells(cx, cy, cz, max_reach);
  const std::size_t i0 = std::min(opt.target_begin, nn), i1 = std::min(opt.target_end, nn);
  std::fill(out.begin(), out.begin() + 3 * i0, 0.0);
  std::fill(out.begin() + 3 * i1, out.end(), 0.0);

#pragma omp parallel for schedule(static)
  for (std::size_t i = i0; i < i1; ++i)
  {
    const double x0 = x[3 * i], y0 = x[3 * i + 1], z0 = x[3 * i + 2];
    const Vec3 u0{u[3 * i], u[3 * i + 1], u[3 * i + 2]};
    // Far rule over every source point: V = sum (r.u_j)(r.wn_j) r/|r|^5 and the
    // symmetric M = sum (r.wn_j) r r^T/|r|^5, so that the sum of (u_j - u0) is V - M u0.
    double v0 = 0, v1 = 0, v2 = 0, m00 = 0, m01 = 0, m02 = 0, m11 = 0, m12 = 0, m22 = 0;
#pragma omp simd reduction(+ : v0, v1, v2, m00, m01, m02, m11, m12, m22)
    for (std::size_t j = 0; j < np; ++j)
    {
      const double rx = yx[j] - x0, ry = yy[j] - y0, rz = yz[j] - z0;
      const double r2 = rx * rx + ry * ry + rz * rz;
      const double ir2 = r2 > 0 ? 1.0 / r2 : 0.0;
      const double ir5 = ir2 * ir2 * std::sqrt(ir2);
      const double rn = (rx * nx[j] + ry * ny[j] + rz * nz[j]) * ir5;
      const double ru = (rx * ux[j] + ry * uy[j] + rz * uz[j]) * rn;
      v0 += ru * rx, v1 += ru * ry, v2 += ru * rz;
      m00 += rn * rx * rx, m01 += rn * rx * ry, m02 += rn * rx * rz;
      m11 += rn * ry * ry, m12 += rn * ry * rz, m22 += rn * rz * rz;
    }
    Vec3 acc{-6 * (v0 - (m00 * u0[0] + m01 * u0[1] + m02 * u0[2])),
             -6 * (v1 - (m01 * u0[0] + m11 * u0[1] + m12 * u0[2])),
             -6 * (v2 - (m02 * u0[0] + m12 * u0[1] + m22 * u0[2]))};
    // Near elements: replace the far rule by the accurate one.
    const Vec3 xt{x0, y0, z0};
    const auto ii = static_cast<std::int32_t>(i);
    cells.around(x0, y0, z0,
                 [&](std::int32_t e)
                 {
                   const double dx = x0 - cx[e], dy = y0 - cy[e], dz = z0 - cz[e];
                   const double reach = opt.correction_factor * diam[e];
                   const std::int32_t* nodes = &tri[3 * e];
                   const bool touches = nodes[0] == ii || nodes[1] == ii || nodes[2] == ii;
                   if (!touches && dx * dx + dy * dy + dz * dz > reach * reach)
                     return;
                   const Tri t = gather(x, tri, u, e);
                   Vec3 coarse{0, 0, 0};
                   rule_on(xt, u0, t, qr, coarse);
                   accurate(xt, u0, t, nodes, ii, opt, acc);
                   for (int d = 0; d < 3; ++d)
                     acc[d] -= coarse[d];
                 });
    for (int d = 0; d < 3; ++d)
      out[3 * i + d] = acc[d] - 4 * M_PI * u0[d];
  }
}

} // namespace capsule::fluid
