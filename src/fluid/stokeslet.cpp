#include "fluid/stokeslet.h"

#include "fluid/boundary_sum.h"
#include "fluid/point_sum.h"
#include "numerics/quadrature.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace capsule::fluid
{
using numerics::collapsed_gauss;
using numerics::dunavant6;
using numerics::dunavant7;
using numerics::gauss_legendre01;
using numerics::TriangleRule;
namespace
{
using namespace point_kernel;


/// One flat triangle with corner positions p and corner loads f.
struct Tri
{
  std::array<Vec3, 3> p, f;
  double area() const { return 0.5 * norm(cross(sub(p[1], p[0]), sub(p[2], p[0]))); }
  Vec3 centroid() const
  {
    return {(p[0][0] + p[1][0] + p[2][0]) / 3, (p[0][1] + p[1][1] + p[2][1]) / 3,
            (p[0][2] + p[1][2] + p[2][2]) / 3};
  }
  double diameter() const
  {
    return std::max({norm(sub(p[1], p[0])), norm(sub(p[2], p[1])), norm(sub(p[0], p[2]))});
  }
  Vec3 at(const std::array<double, 3>& l, const std::array<Vec3, 3>& v) const
  {
    return {l[0] * v[0][0] + l[1] * v[1][0] + l[2] * v[2][0],
            l[0] * v[0][1] + l[1] * v[1][1] + l[2] * v[2][1],
            l[0] * v[0][2] + l[1] * v[1][2] + l[2] * v[2][2]};
  }
};

Tri gather(std::span<const double> x, std::span<const std::int32_t> tri,
           std::span<const double> q, std::size_t e)
{
  Tri t;
  for (int k = 0; k < 3; ++k)
  {
    auto n = tri[3 * e + k];
    for (int d = 0; d < 3; ++d)
    {
      t.p[k][d] = x[3 * n + d];
      t.f[k][d] = q[3 * n + d];
    }
  }
  return t;
}

/// 7-point rule on one triangle.
void far_rule(const Vec3& xt, const Tri& t, Vec3& acc)
{
  const auto& rule = dunavant7();
  double a = t.area();
  for (std::size_t k = 0; k < rule.weights.size(); ++k)
  {
    Vec3 y = t.at(rule.points[k], t.p), f = t.at(rule.points[k], t.f);
    add_stokeslet(sub(xt, y), f, rule.weights[k] * a, acc);
  }
}

/// Recursive split until every piece is far from the target.
void near_rule(const Vec3& xt, const Tri& t, double near_factor, int levels, Vec3& acc)
{
  if (levels == 0 || norm(sub(xt, t.centroid())) > near_factor * t.diameter())
  {
    far_rule(xt, t, acc);
    return;
  }
  auto mid = [](const Vec3& a, const Vec3& b)
  { return Vec3{(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2}; };
  const auto& p = t.p;
  const auto& f = t.f;
  std::array<Vec3, 3> pm{mid(p[0], p[1]), mid(p[1], p[2]), mid(p[2], p[0])};
  std::array<Vec3, 3> fm{mid(f[0], f[1]), mid(f[1], f[2]), mid(f[2], f[0])};
  const Tri kids[4] = {{{p[0], pm[0], pm[2]}, {f[0], fm[0], fm[2]}},
                       {{pm[0], p[1], pm[1]}, {fm[0], f[1], fm[1]}},
                       {{pm[2], pm[1], p[2]}, {fm[2], fm[1], f[2]}},
                       {{pm[0], pm[1], pm[2]}, {fm[0], fm[1], fm[2]}}};
  for (const auto& k : kids)
    near_rule(xt, k, near_factor, levels - 1, acc);
}

/// Element with the target at corner @p c: Duffy map y = p_c + s (a + t (b - a)),
/// dS = 2A s ds dt, |r| = s |a + t(b - a)|, so G dS is bounded. The integrand is
/// linear in s (one Gauss point would do; two are used), smooth in t.
void singular_rule(const Tri& t, int c, const std::vector<double>& gx,
                   const std::vector<double>& gw, Vec3& acc)
{
  const Vec3& pc = t.p[c];
  const Vec3 a = sub(t.p[(c + 1) % 3], pc), b = sub(t.p[(c + 2) % 3], pc);
  const Vec3 &fc = t.f[c], &fa = t.f[(c + 1) % 3], &fb = t.f[(c + 2) % 3];
  const double twoA = 2 * t.area();
  static const double s2[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};
  for (std::size_t j = 0; j < gx.size(); ++j)
  {
    double tt = gx[j];
    Vec3 d{a[0] + tt * (b[0] - a[0]), a[1] + tt * (b[1] - a[1]), a[2] + tt * (b[2] - a[2])};
    double dn = norm(d);
    Vec3 dh{d[0] / dn, d[1] / dn, d[2] / dn};
    for (double s : s2)
    {
      Vec3 f;
      for (int k = 0; k < 3; ++k)
        f[k] = fc[k] + s * ((1 - tt) * (fa[k] - fc[k]) + tt * (fb[k] - fc[k]));
      // G dS = (I + dh dh)/(s dn) * f * twoA * s ds dt
      double w = 0.5 * gw[j] * twoA / dn, df = dot(dh, f);
      for (int k = 0; k < 3; ++k)
        acc[k] += w * (f[k] + dh[k] * df);
    }
  }
}

void check_sizes(std::span<const double> x, std::span<const std::int32_t> tri,
                 std::span<const double> q, std::span<double> v)
{
  if (x.size() % 3 || tri.size() % 3 || q.size() != x.size() || v.size() != x.size())
    throw std::invalid_argument("stokeslet_velocity: array sizes do not match");
}

/// Exact contribution of element e to target i, by the rule the options select.
void element_contribution(std::span<const double> x, const Tri& t,
                          const std::int32_t* nodes, std::int32_t i,
                          const StokesletOptions& opt, const std::vector<double>& gx,
                          const std::vector<double>& gw, Vec3& acc)
{
  const Vec3 xt{x[3 * i], x[3 * i + 1], x[3 * i + 2]};
  for (int c = 0; c < 3; ++c)
    if (nodes[c] == i)
    {
      singular_rule(t, c, gx, gw, acc);
      return;
    }
  near_rule(xt, t, opt.near_factor, opt.max_levels, acc);
}
} // namespace

void stokeslet_velocity_reference(std::span<const double> x,
                                  std::span<const std::int32_t> tri,
                                  std::span<const double> q, double mu,
                                  std::span<double> v, const StokesletOptions& opt)
{
  check_sizes(x, tri, q, v);
  const auto [gx, gw] = gauss_legendre01(opt.singular_points);
  const std::size_t nn = x.size() / 3, ne = tri.size() / 3;
  const double c = -1.0 / (8 * M_PI * mu);
  for (std::size_t i = 0; i < nn; ++i)
  {
    Vec3 acc{0, 0, 0};
    for (std::size_t e = 0; e < ne; ++e)
    {
      Tri t = gather(x, tri, q, e);
      element_contribution(x, t, &tri[3 * e], static_cast<std::int32_t>(i), opt, gx, gw,
                           acc);
    }
    for (int d = 0; d < 3; ++d)
      v[3 * i + d] = c * acc[d];
  }
}

FarRule far_rule_from_string(const std::string& name)
{
  if (name == "vertex")
    return FarRule::vertex;
  if (name == "centroid")
    return FarRule::centroid;
  if (name == "dunavant3")
    return FarRule::dunavant3;
  if (name == "dunavant6")
    return FarRule::dunavant6;
  if (name == "dunavant7")
    return FarRule::dunavant7;
  throw std::invalid_argument("unknown far rule '" + name
                              + "' (vertex, centroid, dunavant3, dunavant6, dunavant7)");
}

std::string to_string(FarRule rule)
{
  switch (rule)
  {
  case FarRule::vertex:
    return "vertex";
  case FarRule::centroid:
    return "centroid";
  case FarRule::dunavant3:
    return "dunavant3";
  case FarRule::dunavant6:
    return "dunavant6";
  default:
    return "dunavant7";
  }
}

FarField far_field_from_string(const std::string& name)
{
  if (name == "direct")
    return FarField::direct;
  if (name == "treecode")
    return FarField::treecode;
  throw std::invalid_argument("unknown far-field method '" + name + "' (direct, treecode)");
}

std::string to_string(FarField f) { return f == FarField::treecode ? "treecode" : "direct"; }

const TriangleRule& interior_rule(FarRule rule)
{
  static const TriangleRule centroid{{{1.0 / 3, 1.0 / 3, 1.0 / 3}}, {1.0}};
  static const TriangleRule d3{
      {{2.0 / 3, 1.0 / 6, 1.0 / 6}, {1.0 / 6, 2.0 / 3, 1.0 / 6}, {1.0 / 6, 1.0 / 6, 2.0 / 3}},
      {1.0 / 3, 1.0 / 3, 1.0 / 3}};
  if (rule == FarRule::centroid)
    return centroid;
  if (rule == FarRule::dunavant3)
    return d3;
  if (rule == FarRule::dunavant6)
    return dunavant6();
  return dunavant7();
}

namespace
{
/// Far-rule contribution of one element to target xt (points at distance 0 skipped,
/// as the global far loop skips them).
void coarse_rule(const Vec3& xt, const Tri& t, FarRule rule, Vec3& acc)
{
  const double a = t.area();
  if (rule == FarRule::vertex)
  {
    for (int k = 0; k < 3; ++k)
    {
      Vec3 r = sub(xt, t.p[k]);
      if (dot(r, r) > 0)
        add_stokeslet(r, t.f[k], a / 3, acc);
    }
    return;
  }
  const auto& qr = interior_rule(rule);
  for (std::size_t k = 0; k < qr.weights.size(); ++k)
  {
    Vec3 r = sub(xt, t.at(qr.points[k], t.p));
    if (dot(r, r) > 0)
      add_stokeslet(r, t.at(qr.points[k], t.f), qr.weights[k] * a, acc);
  }
}

} // namespace

namespace
{
/// The flat three-node triangles of boundary_sum: the load linear on each.
struct FlatTriangles
{
  static constexpr int nodes = 3;
  /// Flat triangles are cheap to split again per target: the pairs' lists would cost
  /// more than they save (measured at icosphere:81920, ~5 % of an evaluation).
  static constexpr bool by_element = false;
  std::span<const double> x;
  std::span<const std::int32_t> tri;
  std::span<const double> q;
  const StokesletOptions& opt;
  const TriangleRule& qr = interior_rule(opt.far_rule);
  std::vector<double> gx{}, gw{};
  std::vector<double> lumped = std::vector<double>(opt.far_rule == FarRule::vertex ? x.size() / 3 : 0, 0.0);

  void prepare(std::size_t e, SourcePoints& src, Vec3& centroid, double& diameter)
  {
    Tri t = gather(x, tri, q, e);
    const double a = t.area();
    if (opt.far_rule == FarRule::vertex)
      for (int k = 0; k < 3; ++k)
        lumped[tri[3 * e + k]] += a / 3;
    else
      for (std::size_t k = 0; k < qr.weights.size(); ++k)
        src.push(t.at(qr.points[k], t.p), t.at(qr.points[k], t.f), qr.weights[k] * a);
    centroid = t.centroid();
    diameter = t.diameter();
  }
  /// The vertex rule: each node's load times a third of the area of its triangles.
  void finish(SourcePoints& src)
  {
    if (opt.far_rule == FarRule::vertex)
      for (std::size_t i = 0; i < x.size() / 3; ++i)
        src.push({x[3 * i], x[3 * i + 1], x[3 * i + 2]},
                 {q[3 * i], q[3 * i + 1], q[3 * i + 2]}, lumped[i]);
  }
  void near_corrections(std::size_t e, std::span<const std::int32_t> targets,
                        std::span<Vec3> out) const
  {
    const Tri t = gather(x, tri, q, e);
    for (std::size_t k = 0; k < targets.size(); ++k)
    {
      const std::int32_t i = targets[k];
      const Vec3 xt{x[3 * i], x[3 * i + 1], x[3 * i + 2]};
      Vec3 coarse{0, 0, 0}, corr{0, 0, 0};
      coarse_rule(xt, t, opt.far_rule, coarse);
      element_contribution(x, t, &tri[3 * e], i, opt, gx, gw, corr);
      for (int d = 0; d < 3; ++d)
        out[k][d] = corr[d] - coarse[d];
    }
  }
};
} // namespace

void stokeslet_velocity(std::span<const double> x, std::span<const std::int32_t> tri,
                        std::span<const double> q, double mu, std::span<double> v,
                        const StokesletOptions& opt)
{
  check_sizes(x, tri, q, v);
  FlatTriangles el{x, tri, q, opt};
  std::tie(el.gx, el.gw) = gauss_legendre01(opt.singular_points);
  boundary_sum(x, tri, mu, v, opt, el, "stokeslet_velocity");
}

void stokeslet_operator_parts(std::span<const double> x, std::span<const std::int32_t> tri,
                              const StokesletOptions& opt, OperatorParts& out)
{
  if (x.size() % 3 || tri.size() % 3)
    throw std::invalid_argument("stokeslet_operator_parts: array sizes do not match");
  const auto [gx, gw] = gauss_legendre01(opt.singular_points);
  auto make = [&, gx = gx, gw = gw](std::span<const double> q)
  {
    FlatTriangles el{x, tri, q, opt};
    el.gx = gx, el.gw = gw;
    return el;
  };
  boundary_operator<FlatTriangles>(x, tri, opt, make, out, "stokeslet_velocity");
  out.sources = [x, tri, opt](std::span<const double> q, SourcePoints& src)
  {
    FlatTriangles el{x, tri, q, opt};
    Vec3 c;
    double d;
    for (std::size_t e = 0; e < tri.size() / 3; ++e)
      el.prepare(e, src, c, d);
    el.finish(src);
  };
}

} // namespace capsule::fluid
