// The treecode far field (fluid/treecode.h) against a plain double loop written here
// (the independent oracle), its convergence in the degree, and the single layer with the
// treecode against the analytic sphere solution.
#include "fluid/double_layer.h"
#include "fluid/far_field_choice.h"
#include "fluid/point_sum.h"
#include "fluid/single_layer.h"
#include "fluid/treecode.h"
#include "mesh/sphere_mesh.h"

#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <vector>

using namespace capsule;

namespace
{
struct Points
{
  std::vector<double> x, y, z, fx, fy, fz;
};

/// sum_j (I/|r| + r r/|r|^3) f_j, r = x_i - y_j, skipping r = 0: the plain loop.
std::vector<double> plain_sum(const std::vector<double>& t, const Points& s)
{
  const std::size_t nt = t.size() / 3;
  std::vector<double> out(3 * nt, 0.0);
  for (std::size_t i = 0; i < nt; ++i)
    for (std::size_t j = 0; j < s.x.size(); ++j)
    {
      const double r[3] = {t[3 * i] - s.x[j], t[3 * i + 1] - s.y[j], t[3 * i + 2] - s.z[j]};
      const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
      if (r2 == 0)
        continue;
      const double ir = 1 / std::sqrt(r2);
      const double rf = (r[0] * s.fx[j] + r[1] * s.fy[j] + r[2] * s.fz[j]) * ir * ir * ir;
      out[3 * i] += s.fx[j] * ir + r[0] * rf;
      out[3 * i + 1] += s.fy[j] * ir + r[1] * rf;
      out[3 * i + 2] += s.fz[j] * ir + r[2] * rf;
    }
  return out;
}

/// max |a - b| / max |b|.
double rel_max(const std::vector<double>& a, const std::vector<double>& b)
{
  double e = 0, m = 0;
  for (std::size_t k = 0; k < b.size(); ++k)
    e = std::max(e, std::abs(a[k] - b[k])), m = std::max(m, std::abs(b[k]));
  return e / m;
}

std::vector<double> tree_sum(const std::vector<double>& t, const Points& s,
                             const fluid::TreecodeOptions& o, std::size_t i0 = 0,
                             std::size_t i1 = std::size_t(-1))
{
  i1 = std::min(i1, t.size() / 3);
  std::vector<double> out(3 * (i1 - i0));
  fluid::treecode_stokeslet_sum(t, i0, i1, s.x.data(), s.y.data(), s.z.data(), s.fx.data(),
                                s.fy.data(), s.fz.data(), s.x.size(), o, out);
  return out;
}

/// Sources on the unit sphere (random directions, random signed forces), z scaled by
/// @p flatten (0: a flat disk, whose clusters have boxes of zero height).
Points sphere_points(std::size_t n, unsigned seed, double flatten = 1)
{
  std::mt19937 g(seed);
  std::normal_distribution<double> nd;
  Points p;
  for (std::size_t k = 0; k < n; ++k)
  {
    double v[3] = {nd(g), nd(g), nd(g)};
    const double r = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    p.x.push_back(v[0] / r), p.y.push_back(v[1] / r), p.z.push_back(flatten * v[2] / r);
    p.fx.push_back(nd(g)), p.fy.push_back(nd(g)), p.fz.push_back(nd(g));
  }
  return p;
}
} // namespace

TEST(Treecode, VectorizedPointSumEqualsThePlainLoop)
{
  // far_sum (AVX-512: rsqrt14 + 2 Newton steps; AVX2: rsqrt + 3; else sqrt) against the
  // plain loop, sources at distances 1e-4 .. 2 and one coincident point (skipped), and
  // lengths that leave every remainder of the vector width.
  for (std::size_t np : {1u, 3u, 5u, 8u, 13u, 1001u})
  {
    Points s = sphere_points(np, 7);
    for (std::size_t j = 0; j < np; ++j)
    {
      const double f = 1e-4 + 2.0 * double(j) / double(np);
      s.x[j] *= f, s.y[j] *= f, s.z[j] *= f;
    }
    const std::vector<double> t{s.x[0], s.y[0], s.z[0], 0.1, -0.2, 0.3};
    const auto ref = plain_sum(t, s);
    for (int i = 0; i < 2; ++i)
    {
      double out[3];
      fluid::far_sum(t[3 * i], t[3 * i + 1], t[3 * i + 2], s.x.data(), s.y.data(), s.z.data(),
                     s.fx.data(), s.fy.data(), s.fz.data(), np, out);
      double m = 0;
      for (int d = 0; d < 3; ++d)
        m = std::max(m, std::abs(ref[3 * i + d]));
      for (int d = 0; d < 3; ++d)
        EXPECT_NEAR(out[d], ref[3 * i + d], 1e-13 * std::max(m, 1.0)) << np << " " << i << " " << d;
    }
  }
}

TEST(Treecode, ConvergesGeometricallyInTheDegreeAgainstThePlainSum)
{
  // 20000 sources on the sphere, 1500 targets on a concentric sphere of radius 1.02
  // (near the sources: the direct part matters too).
  const Points s = sphere_points(20000, 1);
  const Points tp = sphere_points(1500, 2);
  std::vector<double> t;
  for (std::size_t k = 0; k < tp.x.size(); ++k)
    t.insert(t.end(), {1.02 * tp.x[k], 1.02 * tp.y[k], 1.02 * tp.z[k]});
  const auto ref = plain_sum(t, s);
  fluid::TreecodeOptions o;
  o.leaf_size = 128, o.batch_size = 16; // small clusters: several levels at this size
  std::vector<double> err;
  for (int n : {2, 4, 6, 8})
  {
    o.degree = n;
    err.push_back(rel_max(tree_sum(t, s, o), ref));
  }
  // Interpolation error ~ (theta / 2)^n-like: each two degrees gain well over 5x.
  for (std::size_t k = 1; k < err.size(); ++k)
    EXPECT_LT(err[k], err[k - 1] / 5) << "degree " << 2 * k + 2 << ": " << err[k];
  EXPECT_LT(err.back(), 1e-6);
  EXPECT_GT(err.front(), 1e-12); // the approximation is used at all
  // A smaller theta is more accurate at the same degree.
  o.degree = 4, o.theta = 0.4;
  EXPECT_LT(rel_max(tree_sum(t, s, o), ref), err[1]);
}

TEST(Treecode, TargetsOnSourcesSkipTheCoincidentPointAndRangesAgree)
{
  // Targets at the source points themselves (the "vertex" far rule): the r = 0 term is
  // skipped, as the direct sum does; a sub-range of targets gives the same values.
  const Points s = sphere_points(6000, 3);
  std::vector<double> t;
  for (std::size_t k = 0; k < s.x.size(); ++k)
    t.insert(t.end(), {s.x[k], s.y[k], s.z[k]});
  const auto ref = plain_sum(t, s);
  fluid::TreecodeOptions o;
  o.degree = 7, o.leaf_size = 100, o.batch_size = 16;
  const auto all = tree_sum(t, s, o);
  EXPECT_LT(rel_max(all, ref), 1e-6);
  const auto part = tree_sum(t, s, o, 1000, 1500);
  const std::vector<double> ref_part(ref.begin() + 3000, ref.begin() + 4500);
  EXPECT_LT(rel_max(part, ref_part), 1e-6);
}

TEST(Treecode, FlatSourcesWithZeroHeightBoxes)
{
  const Points s = sphere_points(8000, 4, 0.0); // a disk: every box has zero height
  std::vector<double> t;
  for (int k = 0; k < 400; ++k)
    t.insert(t.end(), {0.5 * std::cos(0.1 * k), 0.5 * std::sin(0.1 * k), 0.05 + 0.001 * k});
  // The interpolation in the zero-height direction is exact (every point is on the
  // node plane); the error converges in the degree as in 3D.
  const auto ref = plain_sum(t, s);
  fluid::TreecodeOptions o;
  o.leaf_size = 100, o.batch_size = 16;
  double last = 1;
  for (int n : {4, 6, 8})
  {
    o.degree = n;
    const double e = rel_max(tree_sum(t, s, o), ref);
    EXPECT_TRUE(std::isfinite(e));
    EXPECT_LT(e, last / 4) << "degree " << n;
    last = e;
    std::printf("flat sources, degree %d: %.3e\n", n, e);
  }
  EXPECT_LT(last, 1e-5);
}

TEST(Treecode, RefusesBadSettings)
{
  const Points s = sphere_points(10, 5);
  std::vector<double> t{0, 0, 2};
  fluid::TreecodeOptions o;
  o.degree = 0;
  EXPECT_THROW(tree_sum(t, s, o), std::invalid_argument);
  o.degree = 4, o.theta = 1.0;
  EXPECT_THROW(tree_sum(t, s, o), std::invalid_argument);
}

TEST(Treecode, SingleLayerKeepsTheAnalyticUniformTractionSolution)
{
  // Uniform traction e_x on the unit sphere: v = -2/3 e_x (Stokes drag; Pozrikidis 1992,
  // Sec. 2). With the treecode at its chosen degree the error against the analytic
  // solution is the direct sum's to within a tenth of it, on P1 and P2.
  for (int order : {1, 2})
  {
    auto m = mesh::icosphere(order == 1 ? 5 : 3); // P1 20480, P2 1280 (10242 / 2562 nodes)
    if (order == 2)
      m = mesh::quadratic_sphere(m);
    const std::size_t n = m.num_nodes(), npt = order == 1 ? 3 : 6;
    std::vector<double> q(3 * n, 0.0), vd(3 * n), vt(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      q[3 * i] = 1;
    fluid::StokesletOptions od;
    if (order == 2)
      od.far_rule = fluid::FarRule::dunavant6, od.near_factor = 1.5;
    const auto ch = fluid::choose_far_field("treecode", std::nullopt, 0.6, n, m.num_triangles(),
                                            order, order == 1 ? 3 : 6);
    fluid::StokesletOptions ot = od;
    ot.far_field = fluid::FarField::treecode, ot.treecode.degree = ch.degree;
    fluid::single_layer_velocity(npt, m.x, m.triangles, q, 1.0, vd, od);
    fluid::single_layer_velocity(npt, m.x, m.triangles, q, 1.0, vt, ot);
    double ed = 0, et = 0, diff = 0;
    for (std::size_t i = 0; i < n; ++i)
    {
      ed = std::max(ed, std::hypot(vd[3 * i] + 2.0 / 3, vd[3 * i + 1], vd[3 * i + 2]));
      et = std::max(et, std::hypot(vt[3 * i] + 2.0 / 3, vt[3 * i + 1], vt[3 * i + 2]));
      diff = std::max(diff, std::hypot(vt[3 * i] - vd[3 * i], vt[3 * i + 1] - vd[3 * i + 1],
                                       vt[3 * i + 2] - vd[3 * i + 2]));
    }
    EXPECT_LT(diff, 0.1 * ed) << "order " << order << " degree " << ch.degree;
    EXPECT_NEAR(et, ed, 0.1 * ed);
    // The sampled error (the run's report) sees the same size of error.
    const double sampled = fluid::sampled_far_field_error(npt, m.x, m.triangles, ot);
    EXPECT_LT(sampled, 0.1 * ch.discretization_error);
    EXPECT_GT(sampled, 0.0);
  }
}

TEST(Treecode, AutoChoosesTheDirectSumOnSmallMeshesAndADegreeFromTheMesh)
{
  const auto small = fluid::choose_far_field("auto", std::nullopt, 0.6, 642, 1280, 1, 3);
  EXPECT_EQ(small.method, fluid::FarField::direct);
  const auto big = fluid::choose_far_field("auto", std::nullopt, 0.6, 40962, 81920, 1, 3);
  EXPECT_EQ(big.method, fluid::FarField::treecode);
  EXPECT_LE(fluid::treecode_error_at_degree(big.degree), 0.1 * big.discretization_error);
  EXPECT_GT(fluid::treecode_error_at_degree(big.degree - 1), 0.1 * big.discretization_error);
  const auto fixed = fluid::choose_far_field("auto", 3, 0.6, 40962, 81920, 1, 3);
  EXPECT_EQ(fixed.degree, 3);
  EXPECT_THROW(fluid::choose_far_field("fmm", std::nullopt, 0.6, 10, 10, 1, 3),
               std::invalid_argument);
}

TEST(Treecode, DoubleLayerWithTheTreecodeMatchesTheDirectSum)
{
  // K[u] (double_layer.h) with the far sums (velocity and moment) by the treecode against
  // the direct far sums, P1 icosphere:5120 and P2 icosphere:1280, a smooth u; and the
  // rigid-body identity K[e_x] = -4 pi e_x (exact for any mesh with the direct sum; the
  // treecode keeps it to rounding, since the velocity and moment sums share the proxies).
  for (int order : {1, 2})
  {
    auto m = mesh::icosphere(order == 1 ? 4 : 3);
    if (order == 2)
      m = mesh::quadratic_sphere(m);
    const std::size_t n = m.num_nodes(), npt = order == 1 ? 3 : 6;
    std::vector<double> u(3 * n), kd(3 * n), kt(3 * n), e(3 * n, 0.0), ke(3 * n);
    for (std::size_t i = 0; i < n; ++i)
    {
      u[3 * i] = std::sin(2 * m.x[3 * i + 1]);
      u[3 * i + 1] = m.x[3 * i] * m.x[3 * i + 2];
      u[3 * i + 2] = 1 + m.x[3 * i + 1];
      e[3 * i] = 1;
    }
    fluid::StokesletOptions od;
    od.far_rule = fluid::FarRule::dunavant6;
    fluid::StokesletOptions ot = od;
    ot.far_field = fluid::FarField::treecode, ot.treecode.degree = 6;
    fluid::double_layer_velocity(m.x, m.triangles, u, kd, od, npt);
    fluid::DoubleLayerOperator op(m.x, m.triangles, ot, npt);
    op.apply(u, kt);
    op.apply(e, ke); // the second apply reuses the trees and the moment
    const double rel = rel_max(kt, kd);
    EXPECT_LT(rel, 1e-5) << "order " << order;
    EXPECT_GT(rel, 0.0) << "the treecode is used";
    double rigid = 0;
    for (std::size_t i = 0; i < n; ++i)
      rigid = std::max(rigid, std::hypot(ke[3 * i] + 4 * M_PI, ke[3 * i + 1], ke[3 * i + 2]));
    EXPECT_LT(rigid / (4 * M_PI), 1e-5) << "order " << order;
    std::printf("double layer, order %d: treecode vs direct %.2e, rigid-body identity %.2e\n",
                order, rel, rigid / (4 * M_PI));
  }
}
