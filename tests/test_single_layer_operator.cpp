// The single layer as an operator built once per geometry (fluid/single_layer_operator.h)
// against the production kernel it factors (single_layer_velocity: another code path,
// which sums each near element's correction in place), and against the analytic
// eigenvalue of the sphere that the kernel is verified on.
#include "fluid/single_layer.h"
#include "fluid/single_layer_operator.h"
#include "mesh/sphere_mesh.h"

#include <cmath>
#include <gtest/gtest.h>
#include <vector>

using namespace capsule;

namespace
{
/// A smooth load without symmetry.
std::vector<double> wavy_load(const mesh::SurfaceMesh& m, double phase)
{
  std::vector<double> q(m.x.size());
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    for (int d = 0; d < 3; ++d)
      q[3 * i + d] = std::sin(phase + 3.0 * m.x[3 * i + d] + d * m.x[3 * i + (d + 1) % 3]);
  return q;
}

/// max |a - b| / max |b|.
double relative_difference(const std::vector<double>& a, const std::vector<double>& b)
{
  double d = 0, s = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    d = std::max(d, std::abs(a[k] - b[k])), s = std::max(s, std::abs(b[k]));
  return d / s;
}

void expect_operator_matches_kernel(const mesh::SurfaceMesh& m, const fluid::StokesletOptions& o,
                                    double tolerance)
{
  const std::size_t npt = m.order == 2 ? 6 : 3;
  const fluid::SingleLayerOperator M(npt, m.x, m.triangles, 1.7, o);
  EXPECT_EQ(M.num_nodes(), m.num_nodes());
  EXPECT_GT(M.near_blocks(), m.num_nodes());
  for (double phase : {0.0, 1.3})
  {
    const auto q = wavy_load(m, phase);
    std::vector<double> v(q.size()), w(q.size());
    fluid::single_layer_velocity(npt, m.x, m.triangles, q, 1.7, v, o);
    M.apply(q, w);
    EXPECT_LT(relative_difference(w, v), tolerance)
        << "P" << m.order << " far rule " << fluid::to_string(o.far_rule) << " far field "
        << fluid::to_string(o.far_field) << " targets [" << o.target_begin << ", "
        << o.target_end << ")";
  }
}
} // namespace

TEST(SingleLayerOperator, AppliesTheProductionKernelOnP1AndP2)
{
  const auto p1 = mesh::icosphere(3);
  const auto p2 = mesh::quadratic_sphere(mesh::icosphere(2), 1.0);
  fluid::StokesletOptions o;
  // The run's defaults (dunavant3 beyond 2 diameters, no blend) and the blended near set.
  expect_operator_matches_kernel(p1, o, 1e-12);
  o.correction_blend = 0.5;
  expect_operator_matches_kernel(p1, o, 1e-12);
  o.far_rule = fluid::FarRule::vertex;
  expect_operator_matches_kernel(p1, o, 1e-12);
  o.far_rule = fluid::FarRule::dunavant6;
  expect_operator_matches_kernel(p2, o, 1e-12);
  // The treecode: the same trees and proxies, built once.
  o.far_field = fluid::FarField::treecode;
  o.treecode.leaf_size = 64, o.treecode.batch_size = 16;
  expect_operator_matches_kernel(p2, o, 1e-12);
  o.far_rule = fluid::FarRule::dunavant3;
  expect_operator_matches_kernel(p1, o, 1e-12);
  // A block of targets (an MPI rank's share): the others are 0, the block as the kernel.
  o.target_begin = 100, o.target_end = 400;
  expect_operator_matches_kernel(p1, o, 1e-12);
}

TEST(SingleLayerOperator, KeepsTheSphereEigenvalueOfARigidTranslation)
{
  // A uniform load q on the unit sphere moves it rigidly at v = -2a/(3 mu) q (Stokes drag,
  // Pozrikidis 1992, Sec. 2.4): the operator's error is the kernel's discretization
  // error (below 1 % on icosphere:1280), not more.
  const auto m = mesh::icosphere(3);
  fluid::StokesletOptions o;
  o.far_rule = fluid::FarRule::vertex;
  o.correction_blend = 0.5;
  const fluid::SingleLayerOperator M(3, m.x, m.triangles, 1.0, o);
  std::vector<double> q(m.x.size()), v(m.x.size());
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    q[3 * i] = 1, q[3 * i + 1] = -0.5, q[3 * i + 2] = 0.25;
  M.apply(q, v);
  double err = 0;
  for (std::size_t k = 0; k < q.size(); ++k)
    err = std::max(err, std::abs(v[k] + 2.0 / 3.0 * q[k]));
  EXPECT_LT(err / (2.0 / 3.0), 1e-2);
}

TEST(SingleLayerOperator, RefusesWrongSizes)
{
  const auto m = mesh::icosphere(1);
  EXPECT_THROW(fluid::SingleLayerOperator(4, m.x, m.triangles, 1.0), std::invalid_argument);
  EXPECT_THROW(fluid::SingleLayerOperator(3, m.x, m.triangles, 0.0), std::invalid_argument);
  const fluid::SingleLayerOperator M(3, m.x, m.triangles, 1.0);
  std::vector<double> q(m.x.size() + 3), v(m.x.size());
  EXPECT_THROW(M.apply(q, v), std::invalid_argument);
}
