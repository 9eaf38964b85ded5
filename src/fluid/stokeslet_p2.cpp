#include "fluid/stokeslet_p2.h"

#include "fluid/boundary_sum.h"
#include "fluid/point_sum.h"
#include "numerics/quadrature.h"
#include "mesh/quadratic_triangle.h"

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
using Par = std::array<double, 2>; // parametric point (s, t) = (l1, l2)


/// Parametric points of the six nodes (v0, v1, v2, m01, m12, m20).
constexpr Par node_par[6] = {{0, 0}, {1, 0}, {0, 1}, {0.5, 0}, {0.5, 0.5}, {0, 0.5}};

/// One curved six-node triangle with node positions p and nodal loads f.
struct Tri6
{
  std::array<Vec3, 6> p, f;

  /// Position y, load f and area element J = |y_s x y_t| at (s, t).
  void eval(double s, double t, Vec3& y, Vec3& load, double& J) const
  {
    double N[6], Ns[6], Nt[6];
    mesh::p2_shape(s, t, N, Ns, Nt);
    Vec3 ys{0, 0, 0}, yt{0, 0, 0};
    y = {0, 0, 0}, load = {0, 0, 0};
    for (int k = 0; k < 6; ++k)
      for (int d = 0; d < 3; ++d)
      {
        y[d] += N[k] * p[k][d];
        load[d] += N[k] * f[k][d];
        ys[d] += Ns[k] * p[k][d];
        yt[d] += Nt[k] * p[k][d];
      }
    J = norm(cross(ys, yt));
  }
  Vec3 position(const Par& a) const
  {
    Vec3 y, l;
    double J;
    eval(a[0], a[1], y, l, J);
    return y;
  }
};

Tri6 gather(std::span<const double> x, std::span<const std::int32_t> tri,
            std::span<const double> q, std::size_t e)
{
  Tri6 t;
  for (int k = 0; k < 6; ++k)
  {
    auto n = tri[6 * e + k];
    for (int d = 0; d < 3; ++d)
    {
      t.p[k][d] = x[3 * n + d];
      t.f[k][d] = q[3 * n + d];
    }
  }
  return t;
}

/// Rule @p r on the parametric sub-triangle (a, b, c) of element @p t.
void piece_rule(const Vec3& xt, const Tri6& t, const Par& a, const Par& b, const Par& c,
                const TriangleRule& r, Vec3& acc)
{
  // Area of the parent triangle is 1/2; the piece's share is |det| / 2.
  const double det = std::abs((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
  for (std::size_t k = 0; k < r.weights.size(); ++k)
  {
    const auto& l = r.points[k];
    const double s = l[0] * a[0] + l[1] * b[0] + l[2] * c[0];
    const double u = l[0] * a[1] + l[1] * b[1] + l[2] * c[1];
    Vec3 y, f;
    double J;
    t.eval(s, u, y, f, J);
    Vec3 rr = sub(xt, y);
    if (dot(rr, rr) > 0)
      add_stokeslet(rr, f, r.weights[k] * 0.5 * det * J, acc);
  }
}

const TriangleRule& accurate_rule()
{
  static const TriangleRule r = dunavant7();
  return r;
}

/// Recursive split of the parametric piece (a, b, c) until it is far from the target.
void near_rule(const Vec3& xt, const Tri6& t, const Par& a, const Par& b, const Par& c,
               double near_factor, int levels, Vec3& acc)
{
  const Vec3 ya = t.position(a), yb = t.position(b), yc = t.position(c);
  const Par m{(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3};
  const double diam = std::max({norm(sub(ya, yb)), norm(sub(yb, yc)), norm(sub(yc, ya))});
  if (levels == 0 || norm(sub(xt, t.position(m))) > near_factor * diam)
  {
    piece_rule(xt, t, a, b, c, accurate_rule(), acc);
    return;
  }
  auto mid = [](const Par& u, const Par& v) { return Par{(u[0] + v[0]) / 2, (u[1] + v[1]) / 2}; };
  const Par ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
  near_rule(xt, t, a, ab, ca, near_factor, levels - 1, acc);
  near_rule(xt, t, ab, b, bc, near_factor, levels - 1, acc);
  near_rule(xt, t, ca, bc, c, near_factor, levels - 1, acc);
  near_rule(xt, t, ab, bc, ca, near_factor, levels - 1, acc);
}

/// Duffy rule on the parametric sub-triangle (P, Q1, Q2) whose corner P is the target:
/// xi = P + sigma ((Q1 - P) + tau (Q2 - Q1)), d xi = sigma |det| d sigma d tau, and
/// |r| ~ sigma near P, so G dS is bounded and smooth in (sigma, tau).
void duffy_rule(const Vec3& xt, const Tri6& t, const Par& P, const Par& Q1, const Par& Q2,
                const std::vector<double>& gx, const std::vector<double>& gw, Vec3& acc)
{
  const double det
      = std::abs((Q1[0] - P[0]) * (Q2[1] - P[1]) - (Q2[0] - P[0]) * (Q1[1] - P[1]));
  for (std::size_t i = 0; i < gx.size(); ++i)
    for (std::size_t j = 0; j < gx.size(); ++j)
    {
      const double sg = gx[i], tau = gx[j];
      const double s = P[0] + sg * ((Q1[0] - P[0]) + tau * (Q2[0] - Q1[0]));
      const double u = P[1] + sg * ((Q1[1] - P[1]) + tau * (Q2[1] - Q1[1]));
      Vec3 y, f;
      double J;
      t.eval(s, u, y, f, J);
      add_stokeslet(sub(xt, y), f, gw[i] * gw[j] * sg * det * J, acc);
    }
}

/// Elements holding the target as node @p k: one Duffy sub-triangle from a vertex, two
/// from a mid-edge node (towards the opposite vertex).
void singular_rule(const Tri6& t, int k, const std::vector<double>& gx,
                   const std::vector<double>& gw, Vec3& acc)
{
  const Vec3& xt = t.p[k];
  const Par& P = node_par[k];
  if (k < 3)
  {
    duffy_rule(xt, t, P, node_par[(k + 1) % 3], node_par[(k + 2) % 3], gx, gw, acc);
    return;
  }
  // Mid-edge node k = 3, 4, 5 on edge (A, B) = (0, 1), (1, 2), (2, 0); C opposite.
  const int A = k - 3, B = (k - 2) % 3, C = (k - 1) % 3;
  duffy_rule(xt, t, P, node_par[B], node_par[C], gx, gw, acc);
  duffy_rule(xt, t, P, node_par[C], node_par[A], gx, gw, acc);
}

void check_sizes(std::span<const double> x, std::span<const std::int32_t> tri,
                 std::span<const double> q, std::span<double> v)
{
  if (x.size() % 3 || tri.size() % 6 || q.size() != x.size() || v.size() != x.size())
    throw std::invalid_argument("stokeslet_velocity_p2: array sizes do not match (3 "
                                "values per node, 6 nodes per triangle)");
}

/// Accurate contribution of element e to target i.
void element_contribution(std::span<const double> x, const Tri6& t,
                          const std::int32_t* nodes, std::int32_t i,
                          const StokesletOptions& opt, const std::vector<double>& gx,
                          const std::vector<double>& gw, Vec3& acc)
{
  for (int k = 0; k < 6; ++k)
    if (nodes[k] == i)
    {
      singular_rule(t, k, gx, gw, acc);
      return;
    }
  const Vec3 xt{x[3 * i], x[3 * i + 1], x[3 * i + 2]};
  near_rule(xt, t, node_par[0], node_par[1], node_par[2], opt.near_factor, opt.max_levels,
            acc);
}

const TriangleRule& p2_far_rule(FarRule rule)
{
  static const TriangleRule centroid{{{1.0 / 3, 1.0 / 3, 1.0 / 3}}, {1.0}};
  static const TriangleRule d3{
      {{2.0 / 3, 1.0 / 6, 1.0 / 6}, {1.0 / 6, 2.0 / 3, 1.0 / 6}, {1.0 / 6, 1.0 / 6, 2.0 / 3}},
      {1.0 / 3, 1.0 / 3, 1.0 / 3}};
  switch (rule)
  {
  case FarRule::centroid:
    return centroid;
  case FarRule::dunavant3:
    return d3;
  case FarRule::dunavant6:
    return dunavant6();
  case FarRule::dunavant7:
    return dunavant7();
  default:
    throw std::invalid_argument("stokeslet_velocity_p2: far rule '" + to_string(rule)
                                + "' has no P2 counterpart (the P2 vertex weights "
                                "int N_k dS vanish); use dunavant6 or dunavant7");
  }
}

/// Element centroid (parametric (1/3, 1/3)) and diameter (largest corner distance).
void centroid_and_diameter(const Tri6& t, Vec3& c, double& diam)
{
  c = t.position({1.0 / 3, 1.0 / 3});
  diam = std::max({norm(sub(t.p[0], t.p[1])), norm(sub(t.p[1], t.p[2])),
                   norm(sub(t.p[2], t.p[0]))});
}
} // namespace

void stokeslet_velocity_p2_reference(std::span<const double> x,
                                     std::span<const std::int32_t> tri,
                                     std::span<const double> q, double mu,
                                     std::span<double> v, const StokesletOptions& opt)
{
  check_sizes(x, tri, q, v);
  const auto [gx, gw] = gauss_legendre01(opt.singular_points);
  const std::size_t nn = x.size() / 3, ne = tri.size() / 6;
  const double c = -1.0 / (8 * M_PI * mu);
  for (std::size_t i = 0; i < nn; ++i)
  {
    Vec3 acc{0, 0, 0};
    for (std::size_t e = 0; e < ne; ++e)
      element_contribution(x, gather(x, tri, q, e), &tri[6 * e],
                           static_cast<std::int32_t>(i), opt, gx, gw, acc);
    for (int d = 0; d < 3; ++d)
      v[3 * i + d] = c * acc[d];
  }
}

namespace
{
/// singular_rule()'s Duffy points for a target at node k of any element, tabulated once
/// (they depend on k and the Gauss points only): shape functions and their derivatives
/// at each point (structure of arrays) and the weight gw_i gw_j sigma |det|.
struct SingularTable
{
  std::vector<double> N[6], Ns[6], Nt[6], w;
};

std::array<SingularTable, 6> singular_tables(const std::vector<double>& gx,
                                             const std::vector<double>& gw)
{
  std::array<SingularTable, 6> tab;
  for (int k = 0; k < 6; ++k)
  {
    auto add = [&](const Par& P, const Par& Q1, const Par& Q2)
    {
      const double det
          = std::abs((Q1[0] - P[0]) * (Q2[1] - P[1]) - (Q2[0] - P[0]) * (Q1[1] - P[1]));
      for (std::size_t i = 0; i < gx.size(); ++i)
        for (std::size_t j = 0; j < gx.size(); ++j)
        {
          const double sg = gx[i], tau = gx[j];
          double N[6], Ns[6], Nt[6];
          mesh::p2_shape(P[0] + sg * ((Q1[0] - P[0]) + tau * (Q2[0] - Q1[0])),
                         P[1] + sg * ((Q1[1] - P[1]) + tau * (Q2[1] - Q1[1])), N, Ns, Nt);
          for (int n = 0; n < 6; ++n)
          {
            tab[k].N[n].push_back(N[n]);
            tab[k].Ns[n].push_back(Ns[n]);
            tab[k].Nt[n].push_back(Nt[n]);
          }
          tab[k].w.push_back(gw[i] * gw[j] * sg * det);
        }
    };
    const Par& P = node_par[k];
    if (k < 3)
      add(P, node_par[(k + 1) % 3], node_par[(k + 2) % 3]);
    else
    {
      const int A = k - 3, B = (k - 2) % 3, C = (k - 1) % 3;
      add(P, node_par[B], node_par[C]);
      add(P, node_par[C], node_par[A]);
    }
  }
  return tab;
}

/// singular_rule() from the table: the same points, the sum vectorized over them.
void singular_rule_tabulated(const Tri6& t, int k, const SingularTable& tab, Vec3& acc)
{
  const Vec3& xt = t.p[k];
  double ax = 0, ay = 0, az = 0;
  const std::size_t n = tab.w.size();
#pragma omp simd reduction(+ : ax, ay, az)
  for (std::size_t j = 0; j < n; ++j)
  {
    double y[3] = {0, 0, 0}, f[3] = {0, 0, 0}, ys[3] = {0, 0, 0}, yt[3] = {0, 0, 0};
    for (int m = 0; m < 6; ++m)
    {
      const double N = tab.N[m][j], Ns = tab.Ns[m][j], Nt = tab.Nt[m][j];
      for (int d = 0; d < 3; ++d)
      {
        y[d] += N * t.p[m][d];
        f[d] += N * t.f[m][d];
        ys[d] += Ns * t.p[m][d];
        yt[d] += Nt * t.p[m][d];
      }
    }
    const double nx = ys[1] * yt[2] - ys[2] * yt[1], ny = ys[2] * yt[0] - ys[0] * yt[2],
                 nz = ys[0] * yt[1] - ys[1] * yt[0];
    const double w = tab.w[j] * std::sqrt(nx * nx + ny * ny + nz * nz);
    const double rx = xt[0] - y[0], ry = xt[1] - y[1], rz = xt[2] - y[2];
    const double ir = 1.0 / std::sqrt(rx * rx + ry * ry + rz * rz);
    const double rf = (rx * f[0] + ry * f[1] + rz * f[2]) * ir * ir * ir;
    ax += w * (f[0] * ir + rx * rf);
    ay += w * (f[1] * ir + ry * rf);
    az += w * (f[2] * ir + rz * rf);
  }
  acc[0] += ax, acc[1] += ay, acc[2] += az;
}
} // namespace

namespace
{
/// near_rule()'s recursive split of one element, kept for all its near targets: each
/// piece's corners, centre and diameter are computed once, and each leaf's 7 points
/// (position, weighted load) once, whichever targets use them.
class PieceTree
{
public:
  /// Start over on element @p t (keeps the storage).
  void reset(const Tri6& t, double near_factor)
  {
    tri_ = &t, near_factor_ = near_factor;
    pieces_.clear(), y_.clear(), wf_.clear();
    add(node_par[0], node_par[1], node_par[2]);
  }
  /// acc += the accurate rule of piece @p k at xt: the piece itself when it is far from
  /// xt (or @p levels is 0), otherwise its four children (near_rule's criterion).
  void sum(const Vec3& xt, std::int32_t k, int levels, Vec3& acc)
  {
    if (levels == 0 || norm(sub(xt, pieces_[k].centre)) > near_factor_ * pieces_[k].diam)
    {
      if (pieces_[k].points < 0)
        add_points(k);
      const std::size_t b = pieces_[k].points, n = accurate_rule().weights.size();
      for (std::size_t j = b; j < b + n; ++j)
      {
        const Vec3 r = sub(xt, y_[j]);
        if (dot(r, r) > 0)
          add_stokeslet(r, wf_[j], 1.0, acc);
      }
      return;
    }
    if (pieces_[k].child < 0)
      split(k);
    const std::int32_t c = pieces_[k].child;
    for (std::int32_t j = 0; j < 4; ++j)
      sum(xt, c + j, levels - 1, acc);
  }

private:
  struct Piece
  {
    Par a, b, c;
    Vec3 centre;
    double diam;
    std::int32_t child = -1, points = -1;
  };
  void add(const Par& a, const Par& b, const Par& c)
  {
    const Vec3 ya = tri_->position(a), yb = tri_->position(b), yc = tri_->position(c);
    const Par m{(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3};
    pieces_.push_back({a, b, c, tri_->position(m),
                       std::max({norm(sub(ya, yb)), norm(sub(yb, yc)), norm(sub(yc, ya))})});
  }
  void split(std::int32_t k)
  {
    const Piece p = pieces_[k];
    auto mid = [](const Par& u, const Par& v) { return Par{(u[0] + v[0]) / 2, (u[1] + v[1]) / 2}; };
    const Par ab = mid(p.a, p.b), bc = mid(p.b, p.c), ca = mid(p.c, p.a);
    pieces_[k].child = static_cast<std::int32_t>(pieces_.size());
    add(p.a, ab, ca), add(ab, p.b, bc), add(ca, bc, p.c), add(ab, bc, ca);
  }
  /// piece_rule()'s points on piece k: position y and load times weight and area element.
  void add_points(std::int32_t k)
  {
    const Piece& p = pieces_[k];
    const TriangleRule& r = accurate_rule();
    const double det = std::abs((p.b[0] - p.a[0]) * (p.c[1] - p.a[1])
                                - (p.c[0] - p.a[0]) * (p.b[1] - p.a[1]));
    pieces_[k].points = static_cast<std::int32_t>(y_.size());
    for (std::size_t j = 0; j < r.weights.size(); ++j)
    {
      const auto& l = r.points[j];
      Vec3 y, f;
      double J;
      tri_->eval(l[0] * p.a[0] + l[1] * p.b[0] + l[2] * p.c[0],
                 l[0] * p.a[1] + l[1] * p.b[1] + l[2] * p.c[1], y, f, J);
      const double w = r.weights[j] * 0.5 * det * J;
      y_.push_back(y);
      wf_.push_back({w * f[0], w * f[1], w * f[2]});
    }
  }
  const Tri6* tri_ = nullptr;
  double near_factor_ = 0;
  std::vector<Piece> pieces_;
  std::vector<Vec3> y_, wf_;
};
} // namespace

namespace
{
/// The curved six-node triangles of boundary_sum: position and load quadratic on each.
struct CurvedTriangles
{
  static constexpr int nodes = 6;
  /// One element's split and leaf points serve all its near targets (PieceTree).
  static constexpr bool by_element = true;
  std::span<const double> x;
  std::span<const std::int32_t> tri;
  std::span<const double> q;
  const StokesletOptions& opt;
  const TriangleRule& fr = p2_far_rule(opt.far_rule);
  std::array<SingularTable, 6> singular{};

  void prepare(std::size_t e, SourcePoints& src, Vec3& centroid, double& diameter) const
  {
    const Tri6 t = gather(x, tri, q, e);
    for (std::size_t k = 0; k < fr.weights.size(); ++k)
    {
      Vec3 y, f;
      double J;
      t.eval(fr.points[k][1], fr.points[k][2], y, f, J);
      src.push(y, f, 0.5 * fr.weights[k] * J);
    }
    centroid_and_diameter(t, centroid, diameter);
  }
  void finish(SourcePoints&) const {}
  void near_corrections(std::size_t e, std::span<const std::int32_t> targets,
                        std::span<Vec3> out) const
  {
    const Tri6 t = gather(x, tri, q, e);
    // The far rule's points of e (as prepare() gave them to the far sum), once.
    std::array<Vec3, 16> fy, ff;
    if (fr.weights.size() > fy.size())
      throw std::logic_error("stokeslet_velocity_p2: a far rule of more than 16 points");
    const std::size_t nf = fr.weights.size();
    for (std::size_t k = 0; k < nf; ++k)
    {
      Vec3 f;
      double J;
      t.eval(fr.points[k][1], fr.points[k][2], fy[k], f, J);
      for (int d = 0; d < 3; ++d)
        ff[k][d] = 0.5 * fr.weights[k] * J * f[d];
    }
    thread_local PieceTree pieces;
    pieces.reset(t, opt.near_factor);
    for (std::size_t k = 0; k < targets.size(); ++k)
    {
      const std::int32_t i = targets[k];
      const Vec3 xt{x[3 * i], x[3 * i + 1], x[3 * i + 2]};
      Vec3 corr{0, 0, 0}, coarse{0, 0, 0};
      for (std::size_t j = 0; j < nf; ++j)
      {
        const Vec3 r = sub(xt, fy[j]);
        if (dot(r, r) > 0)
          add_stokeslet(r, ff[j], 1.0, coarse);
      }
      int node = -1;
      for (int n = 0; n < 6; ++n)
        node = tri[6 * e + n] == i ? n : node;
      if (node >= 0)
        singular_rule_tabulated(t, node, singular[node], corr);
      else
        pieces.sum(xt, 0, opt.max_levels, corr);
      for (int d = 0; d < 3; ++d)
        out[k][d] = corr[d] - coarse[d];
    }
  }
};
} // namespace

void stokeslet_velocity_p2(std::span<const double> x, std::span<const std::int32_t> tri,
                           std::span<const double> q, double mu, std::span<double> v,
                           const StokesletOptions& opt)
{
  check_sizes(x, tri, q, v);
  if (!(opt.correction_factor >= 1.0))
    throw std::invalid_argument("stokeslet_velocity_p2: correction_factor must be >= 1");
  CurvedTriangles el{x, tri, q, opt};
  const auto [gx, gw] = gauss_legendre01(opt.singular_points);
  el.singular = singular_tables(gx, gw);
  boundary_sum(x, tri, mu, v, opt, el, "stokeslet_velocity_p2");
}

void stokeslet_p2_operator_parts(std::span<const double> x, std::span<const std::int32_t> tri,
                                 const StokesletOptions& opt, OperatorParts& out)
{
  if (x.size() % 3 || tri.size() % 6)
    throw std::invalid_argument("stokeslet_velocity_p2: array sizes do not match (3 "
                                "values per node, 6 nodes per triangle)");
  const auto [gx, gw] = gauss_legendre01(opt.singular_points);
  const auto singular = singular_tables(gx, gw);
  auto make = [&](std::span<const double> q)
  {
    CurvedTriangles el{x, tri, q, opt};
    el.singular = singular;
    return el;
  };
  boundary_operator<CurvedTriangles>(x, tri, opt, make, out, "stokeslet_velocity_p2");
  out.sources = [x, tri, opt](std::span<const double> q, SourcePoints& src)
  {
    CurvedTriangles el{x, tri, q, opt};
    Vec3 c;
    double d;
    for (std::size_t e = 0; e < tri.size() / 6; ++e)
      el.prepare(e, src, c, d);
    el.finish(src);
  };
}

} // namespace capsule::fluid
