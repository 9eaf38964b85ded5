// Ellipsoid of inertia (Fig. 2, Eq. 25) of meshed ellipsoids with known axes.
#include "geometry/inertia_ellipsoid.h"
#include "geometry/mesh_roughness.h"
#include "geometry/volume_flux.h"
#include "mesh/sphere_mesh.h"

#include <cmath>
#include <random>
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

TEST(InertiaEllipsoid, CurvedSixNodeTrianglesConvergeAtHighOrder)
{
  // The same ellipsoid, its sphere meshes flat (P1) and curved (P2: mid-edge nodes on the
  // sphere, mapped like the vertices, so every node lies on the ellipsoid). Volume
  // 4/3 pi a b c and the axes: P1 converges at order 2, P2 at order 4 (the P2 surface is
  // O(dx^3) off the ellipsoid pointwise, its volume error cancels to O(dx^4)).
  const double a = 1.4, b = 0.8, c = 0.9, th = 0.3 * M_PI;
  auto map = [&](mesh::SurfaceMesh m)
  {
    for (std::size_t i = 0; i < m.num_nodes(); ++i)
    {
      double x = a * m.x[3 * i], y = b * m.x[3 * i + 1], z = c * m.x[3 * i + 2];
      m.x[3 * i] = std::cos(th) * x - std::sin(th) * y + 0.2;
      m.x[3 * i + 1] = std::sin(th) * x + std::cos(th) * y - 0.1;
      m.x[3 * i + 2] = z + 0.05;
    }
    return m;
  };
  const double V = 4.0 / 3 * M_PI * a * b * c;
  double e1[3], e2[3], eL[3];
  for (int k = 0; k < 3; ++k)
  {
    auto flat = mesh::icosphere(k + 2);
    auto m1 = map(flat), m2 = map(mesh::quadratic_sphere(flat));
    auto s1 = geometry::inertia_ellipsoid(m1.x, m1.triangles);
    auto s2 = geometry::inertia_ellipsoid(m2.x, m2.triangles, 2);
    e1[k] = std::abs(s1.volume / V - 1);
    e2[k] = std::abs(s2.volume / V - 1);
    eL[k] = std::max({std::abs(s2.L1 / a - 1), std::abs(s2.L2 / b - 1), std::abs(s2.L3 / c - 1)});
    std::printf("N_E %zu: volume error P1 %.3e, P2 %.3e; P2 axes %.3e\n", flat.num_triangles(),
                e1[k], e2[k], eL[k]);
    EXPECT_NEAR(s2.theta, th, 1e-3);
  }
  // Measured orders (dx halves): P1 ~2, P2 ~4.
  EXPECT_GT(std::log2(e1[1] / e1[2]), 1.8);
  EXPECT_GT(std::log2(e2[1] / e2[2]), 3.5);
  EXPECT_GT(std::log2(eL[1] / eL[2]), 3.5);
  EXPECT_LT(e2[2], e1[2] / 100);
}

// Mesh-scale roughness (the buckling warning): a smooth ellipsoid has none in excess of
// its own projection on its inertia ellipsoid, whatever its stretch; white normal noise of
// amplitude eps * edge gives an excess proportional to eps (the second difference of
// uncorrelated offsets: of order eps, here between 0.5 and 3 eps).
TEST(MeshRoughness, SmoothShapesHaveNoneAndNoiseIsMeasuredLinearly)
{
  auto m = mesh::icosphere(4);
  std::vector<double> x(m.x);
  for (std::size_t i = 0; i < x.size() / 3; ++i)
    x[3 * i] *= 1.4, x[3 * i + 1] *= 0.7; // ellipsoid 1.4 x 0.7 x 1
  const auto s = geometry::inertia_ellipsoid(x, m.triangles);
  const double a[3] = {s.L1, s.L2, s.L3};
  const auto xs = geometry::project_on_ellipsoid(x, s.centroid.data(), a, s.theta);
  const double smooth = geometry::mesh_roughness_excess(x, xs, m.triangles);
  EXPECT_LT(smooth, 1e-3);
  EXPECT_GT(geometry::mesh_roughness(x, m.triangles), 10 * smooth); // the mesh's own level
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  const double edge = 0.5803 * std::sqrt(80.0 / m.num_triangles()); // ~ mean edge (Table I)
  std::vector<double> noise(x.size() / 3);
  for (double& v : noise)
    v = g(rng);
  auto noisy = [&](double eps) {
    std::vector<double> y(x);
    for (std::size_t i = 0; i < y.size() / 3; ++i)
    {
      const double r = std::sqrt(y[3 * i] * y[3 * i] + y[3 * i + 1] * y[3 * i + 1] + y[3 * i + 2] * y[3 * i + 2]);
      for (int k = 0; k < 3; ++k)
        y[3 * i + k] += eps * edge * noise[i] * y[3 * i + k] / r;
    }
    return geometry::mesh_roughness_excess(y, xs, m.triangles);
  };
  const double r1 = noisy(0.01), r2 = noisy(0.02);
  EXPECT_GT(r1, 0.5 * 0.01);
  EXPECT_LT(r1, 3 * 0.01);
  EXPECT_NEAR(r2 / r1, 2.0, 0.1);
}

// The volume flux removed is that of the volume the run measures (issue 36, item 3): on
// curved six-node triangles the flat rule N_i = (area vectors at i) / 3 gave the
// vertices a weight their shape functions do not have, so a velocity moving the vertices
// in and the mid-edge nodes out kept the flat polyhedron's volume and inflated the
// curved one (a drop's wall swelled 4.8 % by t = 3). After remove_volume_flux the rate
// of the measured volume, by central differences of inertia_ellipsoid along u, is zero
// for P1 and P2 alike; the gradient itself matches those differences node by node.
TEST(VolumeFlux, RemovedFromTheMeasuredVolumeOnFlatAndCurvedTriangles)
{
  for (int order : {1, 2})
  {
    const auto flat = mesh::icosphere(2);
    const auto m = order == 2 ? mesh::quadratic_sphere(flat) : flat;
    const std::size_t n = m.num_nodes(), nv = flat.num_nodes();
    std::vector<double> u(3 * n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) // vertices inwards, mid-edge nodes outwards (P2)
        u[3 * i + d] = (i < nv ? -1.0 : 0.5) * m.x[3 * i + d] * (1 + 0.3 * std::sin(3.0 * i));
    auto volume_rate = [&](const std::vector<double>& v)
    {
      const double h = 1e-6;
      std::vector<double> xp = m.x, xm = m.x;
      for (std::size_t k = 0; k < xp.size(); ++k)
        xp[k] += h * v[k], xm[k] -= h * v[k];
      return (geometry::inertia_ellipsoid(xp, m.triangles, order).volume
              - geometry::inertia_ellipsoid(xm, m.triangles, order).volume) / (2 * h);
    };
    const double before = volume_rate(u);
    // the gradient against central differences of the measured volume, node by node
    const auto N = geometry::volume_gradient(m.x, m.triangles, order);
    double worst = 0;
    for (std::size_t k = 0; k < 3 * n; k += 7)
    {
      std::vector<double> e(3 * n, 0.0);
      e[k] = 1;
      worst = std::max(worst, std::abs(volume_rate(e) - N[k]));
    }
    geometry::remove_volume_flux(m.x, m.triangles, order, u);
    const double after = volume_rate(u);
    std::printf("P%d: dV/dt %.3e before, %.3e after; gradient vs differences %.1e\n", order,
                before, after, worst);
    EXPECT_GT(std::abs(before), 0.1);
    EXPECT_LT(std::abs(after), 1e-7);
    EXPECT_LT(worst, 1e-7);
  }
}
