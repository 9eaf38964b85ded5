// Ellipsoid of inertia (Fig. 2, Eq. 25) of meshed ellipsoids with known axes.
#include "geometry/inertia_ellipsoid.h"
#include "mesh/sphere_mesh.h"

#include <cmath>
#include <gtest/gtest.h>

using namespace capsule;

TEST(InertiaEllipsoid, RecoversAxesAndInclinationOfAnEllipsoid)
{
  const double a = 1.4, b = 0.8, c = 0.9, th = 0.3 * M_PI;
  auto m = mesh::icosphere(5); // 20480 triangles
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
  {
    double x = a * m.x[3 * i], y = b * m.x[3 * i + 1], z = c * m.x[3 * i + 2];
    m.x[3 * i] = std::cos(th) * x - std::sin(th) * y + 0.2;
    m.x[3 * i + 1] = std::sin(th) * x + std::cos(th) * y - 0.1;
    m.x[3 * i + 2] = z + 0.05;
  }
  auto s = geometry::inertia_ellipsoid(m.x, m.triangles);
  // The inscribed polyhedron is smaller by O(dx^2) ~ 1e-3.
  EXPECT_NEAR(s.L1, a, 2e-3 * a);
  EXPECT_NEAR(s.L2, b, 2e-3 * b);
  EXPECT_NEAR(s.L3, c, 2e-3 * c);
  EXPECT_NEAR(s.D12, (a - b) / (a + b), 1e-4);
  EXPECT_NEAR(s.theta, th, 1e-6);
  EXPECT_NEAR(s.volume, 4.0 / 3.0 * M_PI * a * b * c, 4e-3 * s.volume);
  EXPECT_NEAR(s.centroid[0], 0.2, 1e-10);
}

TEST(InertiaEllipsoid, InclinationIsFoldedIntoHalfOpenInterval)
{
  auto m = mesh::icosphere(3);
  const double th = -0.2 * M_PI;
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
  {
    double x = 2 * m.x[3 * i], y = m.x[3 * i + 1];
    m.x[3 * i] = std::cos(th) * x - std::sin(th) * y;
    m.x[3 * i + 1] = std::sin(th) * x + std::cos(th) * y;
  }
  EXPECT_NEAR(geometry::inertia_ellipsoid(m.x, m.triangles).theta, th, 1e-9);
}
