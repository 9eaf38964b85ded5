// The short-range repulsion between capsules and with the plane wall (driver/contact_load.h,
// issue 38): no net force between two surfaces, pushes apart, zero beyond its range, and the
// wall's push along its normal.
#include "driver/contact_load.h"
#include "mesh/sphere_mesh.h"
#include "mesh/surface_mesh.h"

#include <gtest/gtest.h>

using namespace capsule;

namespace
{
/// Lumped node areas (a third of each incident flat triangle's).
std::vector<double> node_areas(const mesh::SurfaceMesh& m)
{
  std::vector<double> A(m.num_nodes(), 0.0);
  for (std::size_t e = 0; e < m.num_triangles(); ++e)
  {
    const std::int32_t* t = &m.triangles[3 * e];
    numerics::Vec3 X[3];
    for (int c = 0; c < 3; ++c)
      X[c] = {m.x[3 * t[c]], m.x[3 * t[c] + 1], m.x[3 * t[c] + 2]};
    const double a = 0.5 * numerics::norm(numerics::cross(numerics::sub(X[1], X[0]), numerics::sub(X[2], X[0])));
    for (int c = 0; c < 3; ++c)
      A[t[c]] += a / 3;
  }
  return A;
}
} // namespace

TEST(ContactLoad, PushesTwoSurfacesApartWithNoNetForce)
{
  const auto s = mesh::icosphere(2);
  for (double gap : {0.05, 0.15, 0.4})
  {
    mesh::SurfaceMesh a = s, b = s;
    for (std::size_t i = 0; i < s.num_nodes(); ++i)
      b.x[3 * i] += 2 + gap;
    const auto u = mesh::disjoint_union({a, b});
    const std::size_t n = s.triangles.size();
    driver::ContactLoad c;
    c.range = 0.3, c.strength = 2.0;
    c.surfaces = {std::span<const std::int32_t>(u.triangles).subspan(0, n),
                  std::span<const std::int32_t>(u.triangles).subspan(n, n)};
    std::vector<double> q(u.x.size(), 0.0);
    const std::size_t pairs = c.add(u.x, q);
    const auto A = node_areas(u);
    double F[2][3] = {{0, 0, 0}, {0, 0, 0}};
    for (std::size_t i = 0; i < u.num_nodes(); ++i)
      for (int d = 0; d < 3; ++d)
        F[i < s.num_nodes() ? 0 : 1][d] += q[3 * i + d] * A[i];
    if (gap >= 0.3)
    {
      EXPECT_EQ(pairs, 0u);
      continue;
    }
    EXPECT_GT(pairs, 0u);
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(F[0][d] + F[1][d], 0.0, 1e-14) << "no net force";
    // q is minus the force on the fluid: the first sphere is pushed to -x, so q_x > 0.
    EXPECT_GT(F[0][0], 0) << "the first sphere pushed away from the second";
    EXPECT_LT(F[1][0], 0);
  }
}

TEST(ContactLoad, PushesAwayFromTheWallWithinRange)
{
  auto s = mesh::icosphere(2);
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    s.x[3 * i + 1] += 1.1; // lowest node 0.1 over y = 0
  const fluid::PlaneWall w{1, 0.0};
  driver::ContactLoad c;
  c.range = 0.2, c.strength = 3.0;
  c.surfaces = {s.triangles};
  c.wall = &w;
  std::vector<double> q(s.x.size(), 0.0);
  EXPECT_GT(c.add(s.x, q), 0u);
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
  {
    const double h = s.x[3 * i + 1];
    const double expect = h < 0.2 ? -3.0 * (1 - h / 0.2) * (1 - h / 0.2) : 0.0;
    EXPECT_NEAR(q[3 * i + 1], expect, 1e-14) << "node " << i << " at height " << h;
    EXPECT_EQ(q[3 * i], 0.0);
    EXPECT_EQ(q[3 * i + 2], 0.0);
  }
}
