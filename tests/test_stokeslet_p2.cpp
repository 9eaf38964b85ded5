// Stokeslet single layer (Eq. 14) on curved six-node (P2) triangles against analytic
// sphere solutions, with the measured convergence orders, P1 beside P2.
#include "fluid/stokeslet.h"
#include "fluid/stokeslet_p2.h"
#include "mesh/sphere_mesh.h"

#include <cmath>
#include <functional>
#include <gtest/gtest.h>
#include <omp.h>
#include <vector>

using namespace capsule;

namespace
{
using Field = std::function<std::array<double, 3>(const double*)>;

/// Max over nodes of |v - lambda f| / max |lambda f| for the density q = f(x) at the
/// nodes, v from the P2 (order 2 mesh) or P1 kernel.
double eigen_error(const mesh::SurfaceMesh& m, const Field& f, double lambda, bool production,
                   const fluid::StokesletOptions& opt = {})
{
  const std::size_t n = m.num_nodes();
  std::vector<double> q(3 * n), v(3 * n);
  for (std::size_t i = 0; i < n; ++i)
  {
    auto fi = f(&m.x[3 * i]);
    for (int d = 0; d < 3; ++d)
      q[3 * i + d] = fi[d];
  }
  if (m.order == 2)
  {
    if (production)
      fluid::stokeslet_velocity_p2(m.x, m.triangles, q, 1.0, v, opt);
    else
      fluid::stokeslet_velocity_p2_reference(m.x, m.triangles, q, 1.0, v, opt);
  }
  else
    fluid::stokeslet_velocity(m.x, m.triangles, q, 1.0, v, opt);
  double err = 0, scale = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d)
    {
      err = std::max(err, std::abs(v[3 * i + d] - lambda * q[3 * i + d]));
      scale = std::max(scale, std::abs(lambda * q[3 * i + d]));
    }
  return err / scale;
}

// Analytic single-layer eigenpairs on the sphere |x| = a (mu = 1), with Eq. 14's sign
// v = -(1/8 pi mu) int G . q dS:
//  - uniform q: the rigid translation, v = -2a/(3 mu) q (Stokes drag 6 pi mu a U = 4 pi
//    a^2 q; Pozrikidis 1992, Boundary Integral and Singularity Methods, Sec. 2.4);
//  - toroidal q = x x grad Y_l (Y_l a surface harmonic): v = -a/((2l+1) mu) q. Lamb's
//    solution (Lamb 1932, Hydrodynamics, Sec. 335; Happel & Brenner 1965, Sec. 3.2):
//    the velocity r x grad Y_l on r = a continues as (a/r)^(l+1) outside and (r/a)^l
//    inside, both pressure free, and the traction jump across r = a is
//    (2l + 1) mu / a times it. l = 1 is the rigid rotation (torque 8 pi mu a^3 Omega).
const double a = 1.0;
const Field uniform = [](const double*) { return std::array<double, 3>{1.0, 0.3, -0.2}; };
const Field rotation = [](const double* x) // Omega x x, Omega = (0.2, -0.5, 1)
{ return std::array<double, 3>{-0.5 * x[2] - x[1], x[0] - 0.2 * x[2], 0.2 * x[1] + 0.5 * x[0]}; };
const Field toroidal2 = [](const double* x) // x x grad(x z) = (x y, z^2 - x^2, -y z)
{ return std::array<double, 3>{x[0] * x[1], x[2] * x[2] - x[0] * x[0], -x[1] * x[2]}; };

struct Series
{
  std::vector<double> h, e;
  double order(std::size_t k) const
  {
    return std::log(e[k - 1] / e[k]) / std::log(h[k - 1] / h[k]);
  }
};

Series series(const Field& f, double lambda, bool p2, std::initializer_list<int> levels,
              bool production = true)
{
  Series s;
  for (int level : levels)
  {
    auto flat = mesh::icosphere(level, a);
    s.h.push_back(mesh::table1_mesh_size(flat));
    // P2: Dunavant's 6 points beyond 2 element diameters (degree 4: the P2 load times
    // the curved area element); P1: the production default.
    fluid::StokesletOptions o;
    if (p2)
      o.far_rule = fluid::FarRule::dunavant6;
    s.e.push_back(eigen_error(p2 ? mesh::quadratic_sphere(flat, a) : flat, f, lambda,
                              production, o));
  }
  return s;
}

void print(const char* name, const Series& s)
{
  std::printf("%s:", name);
  for (std::size_t k = 0; k < s.h.size(); ++k)
    std::printf(" dx %.4f err %.3e%s", s.h[k], s.e[k],
                k ? (" (order " + std::to_string(s.order(k)).substr(0, 4) + ")").c_str() : "");
  std::printf("\n");
}
} // namespace

TEST(StokesletP2, QuadraticSphereKeepsTheVerticesAndPutsMidEdgeNodesOnTheSphere)
{
  auto flat = mesh::icosphere(2, 1.7);
  auto m = mesh::quadratic_sphere(flat, 1.7);
  EXPECT_EQ(m.order, 2);
  EXPECT_EQ(m.num_triangles(), flat.num_triangles());
  // Euler: V - E + F = 2 with E = 3F/2 edges, one mid-edge node each.
  EXPECT_EQ(m.num_nodes(), flat.num_nodes() + 3 * flat.num_triangles() / 2);
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    EXPECT_NEAR(std::hypot(m.x[3 * i], m.x[3 * i + 1], m.x[3 * i + 2]), 1.7, 1e-12);
  for (std::size_t k = 0; k < 3 * flat.num_nodes(); ++k)
    EXPECT_EQ(m.x[k], flat.x[k]);
}

TEST(StokesletP2, UniformAndToroidalDensitiesConvergeAtThirdOrderOrBetter)
{
  // icosphere levels 1-3 (N_E = 80, 320, 1280) as P2, levels 2-4 as P1 for comparison.
  auto p2u = series(uniform, -2 * a / 3, true, {1, 2, 3});
  auto p2r = series(rotation, -a / 3, true, {1, 2, 3});
  auto p2t = series(toroidal2, -a / 5, true, {1, 2, 3});
  auto p1u = series(uniform, -2 * a / 3, false, {2, 3, 4});
  print("P2 uniform", p2u);
  print("P2 rotation (l = 1)", p2r);
  print("P2 toroidal l = 2", p2t);
  print("P1 uniform", p1u);
  for (const Series* s : {&p2u, &p2r, &p2t})
  {
    // Measured: orders 3.0-4.0 (bench/stokeslet_p1_p2 carries them to N_E = 5120).
    EXPECT_GT(s->order(2), 2.8);
    EXPECT_LT(s->e[2], 5e-5);
  }
  // P2 on 1280 triangles beats P1 on 5120.
  EXPECT_LT(p2u.e[2], p1u.e[2] / 10);
}

TEST(StokesletP2, ProductionKernelMatchesTheReference)
{
  auto m = mesh::quadratic_sphere(mesh::icosphere(2, a), a);
  // Every element corrected: the production kernel computes the reference's sum.
  fluid::StokesletOptions all;
  all.correction_factor = 100;
  const double e_ref = eigen_error(m, toroidal2, -a / 5, false);
  const double e_all = eigen_error(m, toroidal2, -a / 5, true, all);
  EXPECT_NEAR(e_all, e_ref, 1e-12);
  // Dunavant's 6 points beyond 2 diameters: the split error is below the
  // discretization error (measured: the same 3.359e-4; dunavant3 gives 4.3e-4).
  fluid::StokesletOptions d6;
  d6.far_rule = fluid::FarRule::dunavant6;
  const double e_def = eigen_error(m, toroidal2, -a / 5, true, d6);
  std::printf("toroidal l = 2 on P2 icosphere:320: reference %.3e, production %.3e\n", e_ref,
              e_def);
  EXPECT_LT(std::abs(e_def - e_ref), 0.2 * e_ref);
}

TEST(StokesletP2, NearFieldDoesNotDependOnThreadsOrTargetSplit)
{
  // The near pairs are computed element by element and summed target by target in a fixed
  // order: one thread, two threads and two target halves (the MPI split) give the same bits.
  auto m = mesh::quadratic_sphere(mesh::icosphere(2, a), a);
  const std::size_t n = m.num_nodes();
  std::vector<double> q(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d)
      q[3 * i + d] = std::sin(1.0 + 3.0 * m.x[3 * i + d] + d * m.x[3 * i + (d + 1) % 3]);
  fluid::StokesletOptions o;
  o.far_rule = fluid::FarRule::dunavant6;
  o.near_factor = 1.5;
  const int threads = omp_get_max_threads();
  std::vector<double> v1(3 * n), v2(3 * n), lo(3 * n), hi(3 * n);
  omp_set_num_threads(1);
  fluid::stokeslet_velocity_p2(m.x, m.triangles, q, 1.0, v1, o);
  omp_set_num_threads(2);
  fluid::stokeslet_velocity_p2(m.x, m.triangles, q, 1.0, v2, o);
  auto half = o;
  half.target_end = n / 2;
  fluid::stokeslet_velocity_p2(m.x, m.triangles, q, 1.0, lo, half);
  half.target_begin = n / 2, half.target_end = n;
  fluid::stokeslet_velocity_p2(m.x, m.triangles, q, 1.0, hi, half);
  omp_set_num_threads(threads);
  for (std::size_t k = 0; k < 3 * n; ++k)
  {
    ASSERT_EQ(v1[k], v2[k]) << k;
    ASSERT_EQ(v1[k], lo[k] + hi[k]) << k;
  }
}

TEST(StokesletP2, RefusesTheVertexRuleAndWrongSizes)
{
  auto m = mesh::quadratic_sphere(mesh::icosphere(1, a), a);
  std::vector<double> q(m.x.size(), 1.0), v(m.x.size());
  fluid::StokesletOptions o;
  o.far_rule = fluid::FarRule::vertex;
  EXPECT_THROW(fluid::stokeslet_velocity_p2(m.x, m.triangles, q, 1.0, v, o),
               std::invalid_argument);
  std::vector<std::int32_t> tri3(m.triangles.begin(), m.triangles.begin() + 9);
  EXPECT_THROW(fluid::stokeslet_velocity_p2(m.x, tri3, q, 1.0, v), std::invalid_argument);
}
