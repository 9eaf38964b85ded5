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

namespace
{
/// The 3x3 block B = -6 w (r.n)/|r|^5 r r^T of one quadrature point (r = y - x0): the
/// point adds B (u(y) - u0) to K[u](x0). Zero at r = 0.
std::array<double, 9> point_block(const Vec3& r, const Vec3& n, double w)
{
  std::array<double, 9> b{};
  const double r2 = dot(r, r);
  if (!(r2 > 0))
    return b;
  const double ir2 = 1.0 / r2, c = -6 * w * dot(r, n) * ir2 * ir2 * std::sqrt(ir2);
  for (int a = 0; a < 3; ++a)
    for (int d = 0; d < 3; ++d)
      b[3 * a + d] = c * r[a] * r[d];
  return b;
}

/// Blocks of target i: node -> 3x3 block (accumulated), kept as a short list.
struct TargetBlocks
{
  std::vector<std::int32_t> nodes;
  std::vector<std::array<double, 9>> blocks;
  void add(std::int32_t node, const std::array<double, 9>& b, double f)
  {
    std::size_t k = 0;
    while (k < nodes.size() && nodes[k] != node)
      ++k;
    if (k == nodes.size())
      nodes.push_back(node), blocks.push_back({});
    for (int d = 0; d < 9; ++d)
      blocks[k][d] += f * b[d];
  }
};

/// The blocks of one element for one target: its three nodes' and the target's (-u0).
using ElementBlocks = std::array<std::array<double, 9>, 4>;

/// Rule @p rule on the piece with corners @p p (barycentric corners @p lp in the element)
/// of an element with normal n and piece area @p area: adds f x the blocks of its points
/// to @p eb (u(y) = sum_k l_k u_k on the element's nodes; -u0 on the target).
void rule_blocks(const Vec3& x0, const std::array<Vec3, 3>& p,
                 const std::array<std::array<double, 3>, 3>& lp, const Vec3& n, double area,
                 const numerics::TriangleRule& rule, double f, ElementBlocks& eb)
{
  for (std::size_t q = 0; q < rule.weights.size(); ++q)
  {
    const auto& l = rule.points[q];
    Vec3 y;
    std::array<double, 3> le{};
    for (int d = 0; d < 3; ++d)
    {
      y[d] = l[0] * p[0][d] + l[1] * p[1][d] + l[2] * p[2][d];
      le[d] = l[0] * lp[0][d] + l[1] * lp[1][d] + l[2] * lp[2][d];
    }
    const auto b = point_block(sub(y, x0), n, rule.weights[q] * area);
    for (int d = 0; d < 9; ++d)
    {
      for (int k = 0; k < 3; ++k)
        eb[k][d] += f * le[k] * b[d];
      eb[3][d] -= f * b[d];
    }
  }
}

/// The accurate rule's blocks (recursive split, 7 points per piece), as near_rule.
void near_blocks(const Vec3& x0, const std::array<Vec3, 3>& p,
                 const std::array<std::array<double, 3>, 3>& lp, const Vec3& n, double area,
                 double near_factor, int levels, ElementBlocks& eb)
{
  const Vec3 c{(p[0][0] + p[1][0] + p[2][0]) / 3, (p[0][1] + p[1][1] + p[2][1]) / 3,
               (p[0][2] + p[1][2] + p[2][2]) / 3};
  const double diam = std::max({norm(sub(p[1], p[0])), norm(sub(p[2], p[1])), norm(sub(p[0], p[2]))});
  if (levels == 0 || norm(sub(x0, c)) > near_factor * diam)
  {
    rule_blocks(x0, p, lp, n, area, numerics::dunavant7(), 1.0, eb);
    return;
  }
  auto mid = [](const auto& a, const auto& b)
  {
    std::decay_t<decltype(a)> m;
    for (int d = 0; d < 3; ++d)
      m[d] = (a[d] + b[d]) / 2;
    return m;
  };
  const std::array<Vec3, 3> pm{mid(p[0], p[1]), mid(p[1], p[2]), mid(p[2], p[0])};
  const std::array<std::array<double, 3>, 3> lm{mid(lp[0], lp[1]), mid(lp[1], lp[2]), mid(lp[2], lp[0])};
  const std::array<std::array<Vec3, 3>, 4> kp{{{p[0], pm[0], pm[2]}, {pm[0], p[1], pm[1]},
                                               {pm[2], pm[1], p[2]}, {pm[0], pm[1], pm[2]}}};
  const std::array<std::array<std::array<double, 3>, 3>, 4> kl{
      {{lp[0], lm[0], lm[2]}, {lm[0], lp[1], lm[1]}, {lm[2], lm[1], lp[2]}, {lm[0], lm[1], lm[2]}}};
  for (int k = 0; k < 4; ++k)
    near_blocks(x0, kp[k], kl[k], n, area / 4, near_factor, levels - 1, eb);
}
} // namespace

struct DoubleLayerOperator::Data
{
  std::size_t nn = 0, i0 = 0, i1 = 0, npe = 0;
  std::vector<double> x;
  std::vector<std::int32_t> tri;
  const numerics::TriangleRule* qr = nullptr;
  std::vector<double> yx, yy, yz, nx, ny, nz; ///< far-rule points and weighted normals
  std::vector<std::int32_t> start, node;      ///< near blocks of each target (CSR)
  std::vector<std::array<double, 9>> block;
};

DoubleLayerOperator::DoubleLayerOperator(std::span<const double> x,
                                         std::span<const std::int32_t> tri,
                                         const StokesletOptions& opt)
    : _d(std::make_unique<Data>())
{
  std::vector<double> zero(x.size(), 0.0), out(x.size());
  check(x, tri, zero, out, opt);
  Data& D = *_d;
  const std::size_t nn = x.size() / 3, ne = tri.size() / 3;
  D.nn = nn;
  D.x.assign(x.begin(), x.end());
  D.tri.assign(tri.begin(), tri.end());
  D.qr = &interior_rule(opt.far_rule);
  D.npe = D.qr->weights.size();
  const std::size_t np = ne * D.npe;
  D.yx.resize(np), D.yy.resize(np), D.yz.resize(np), D.nx.resize(np), D.ny.resize(np), D.nz.resize(np);
  std::vector<double> cx(ne), cy(ne), cz(ne), diam(ne);
  std::vector<Tri> tris(ne);
  double max_reach = 0;
  for (std::size_t e = 0; e < ne; ++e)
  {
    const Tri t = gather(x, tri, zero, e);
    tris[e] = t;
    for (std::size_t k = 0; k < D.npe; ++k)
    {
      const std::size_t j = e * D.npe + k;
      const Vec3 y = t.at(D.qr->points[k], t.p);
      const double w = D.qr->weights[k] * t.area;
      D.yx[j] = y[0], D.yy[j] = y[1], D.yz[j] = y[2];
      D.nx[j] = w * t.n[0], D.ny[j] = w * t.n[1], D.nz[j] = w * t.n[2];
    }
    const Vec3 c = t.centroid();
    cx[e] = c[0], cy[e] = c[1], cz[e] = c[2];
    diam[e] = t.diameter();
    max_reach = std::max(max_reach, opt.correction_factor * diam[e]);
  }
  const CellList cells(cx, cy, cz, max_reach);
  D.i0 = std::min(opt.target_begin, nn), D.i1 = std::min(opt.target_end, nn);
  const std::array<std::array<double, 3>, 3> corners{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  std::vector<TargetBlocks> tb(D.i1 - D.i0);
#pragma omp parallel for schedule(dynamic, 16)
  for (std::size_t i = D.i0; i < D.i1; ++i)
  {
    const Vec3 x0{x[3 * i], x[3 * i + 1], x[3 * i + 2]};
    const auto ii = static_cast<std::int32_t>(i);
    TargetBlocks& b = tb[i - D.i0];
    cells.around(x0[0], x0[1], x0[2],
                 [&](std::int32_t e)
                 {
                   const double dx = x0[0] - cx[e], dy = x0[1] - cy[e], dz = x0[2] - cz[e];
                   const double reach = opt.correction_factor * diam[e];
                   const std::int32_t* nodes = &tri[3 * e];
                   const bool touches = nodes[0] == ii || nodes[1] == ii || nodes[2] == ii;
                   if (!touches && dx * dx + dy * dy + dz * dz > reach * reach)
                     return;
                   const Tri& t = tris[e];
                   // accurate (0 on a triangle holding the target) minus the far rule
                   ElementBlocks eb{};
                   rule_blocks(x0, t.p, corners, t.n, t.area, *D.qr, -1.0, eb);
                   if (!touches)
                     near_blocks(x0, t.p, corners, t.n, t.area, opt.near_factor,
                                 opt.max_levels, eb);
                   for (int k = 0; k < 3; ++k)
                     b.add(nodes[k], eb[k], 1.0);
                   b.add(ii, eb[3], 1.0);
                 });
  }
  D.start.assign(1, 0);
  for (const auto& b : tb)
  {
    D.node.insert(D.node.end(), b.nodes.begin(), b.nodes.end());
    D.block.insert(D.block.end(), b.blocks.begin(), b.blocks.end());
    D.start.push_back(static_cast<std::int32_t>(D.node.size()));
  }
}

DoubleLayerOperator::~DoubleLayerOperator() = default;

void DoubleLayerOperator::apply(std::span<const double> u, std::span<double> out) const
{
  const Data& D = *_d;
  if (u.size() != 3 * D.nn || out.size() != 3 * D.nn)
    throw std::invalid_argument("DoubleLayerOperator::apply: array sizes do not match");
  const std::size_t ne = D.tri.size() / 3, np = ne * D.npe;
  // u at the far-rule points (linear on each triangle).
  std::vector<double> ux(np), uy(np), uz(np);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t k = 0; k < D.npe; ++k)
    {
      const auto& l = D.qr->points[k];
      const std::int32_t* v = &D.tri[3 * e];
      const std::size_t j = e * D.npe + k;
      ux[j] = l[0] * u[3 * v[0]] + l[1] * u[3 * v[1]] + l[2] * u[3 * v[2]];
      uy[j] = l[0] * u[3 * v[0] + 1] + l[1] * u[3 * v[1] + 1] + l[2] * u[3 * v[2] + 1];
      uz[j] = l[0] * u[3 * v[0] + 2] + l[1] * u[3 * v[1] + 2] + l[2] * u[3 * v[2] + 2];
    }
  std::fill(out.begin(), out.begin() + 3 * D.i0, 0.0);
  std::fill(out.begin() + 3 * D.i1, out.end(), 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t i = D.i0; i < D.i1; ++i)
  {
    const Vec3 u0{u[3 * i], u[3 * i + 1], u[3 * i + 2]};
    double f[9];
    far_stresslet_sum(D.x[3 * i], D.x[3 * i + 1], D.x[3 * i + 2], D.yx.data(), D.yy.data(),
                      D.yz.data(), D.nx.data(), D.ny.data(), D.nz.data(), ux.data(), uy.data(),
                      uz.data(), np, f);
    // -6 (V - M u0) of the far rule over every point (its own zero-distance points skipped)
    Vec3 acc{-6 * (f[0] - (f[3] * u0[0] + f[4] * u0[1] + f[5] * u0[2])),
             -6 * (f[1] - (f[4] * u0[0] + f[6] * u0[1] + f[7] * u0[2])),
             -6 * (f[2] - (f[5] * u0[0] + f[7] * u0[1] + f[8] * u0[2]))};
    // the near corrections: sum over the blocks of this target
    const std::size_t r = i - D.i0;
    for (auto k = D.start[r]; k < D.start[r + 1]; ++k)
    {
      const auto& b = D.block[k];
      const std::int32_t m = D.node[k];
      for (int a = 0; a < 3; ++a)
        acc[a] += b[3 * a] * u[3 * m] + b[3 * a + 1] * u[3 * m + 1] + b[3 * a + 2] * u[3 * m + 2];
    }
    for (int d = 0; d < 3; ++d)
      out[3 * i + d] = acc[d] - 4 * M_PI * u0[d];
  }
}

void double_layer_velocity(std::span<const double> x, std::span<const std::int32_t> tri,
                           std::span<const double> u, std::span<double> out,
                           const StokesletOptions& opt)
{
  check(x, tri, u, out, opt);
  DoubleLayerOperator(x, tri, opt).apply(u, out);
}

} // namespace capsule::fluid
