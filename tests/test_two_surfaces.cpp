// The single layer over a list of surfaces (issue 38): two rigid spheres along their line
// of centres, one mesh of two components (mesh::disjoint_union), moving together against
// the exact drag of Stimson & Jeffery (1926) and towards each other against Maude (1961) /
// Brenner (1961). The near corrections between the two surfaces come from the same
// distance test as within one surface, so a small gap is integrated by subdividing the
// other sphere's elements; what a small gap lacks is the mesh to resolve its load.
#include "fluid/point_dipole.h"
#include "mesh/sphere_mesh.h"
#include "sphere_drag_references.h"

#include <gtest/gtest.h>

using namespace capsule;
using namespace capsule::reference;

TEST(TwoSurfaces, TheUnionKeepsEachSurface)
{
  const auto s = mesh::icosphere(1);
  const auto u = mesh::disjoint_union({s, s});
  EXPECT_EQ(u.num_nodes(), 2 * s.num_nodes());
  EXPECT_EQ(u.num_triangles(), 2 * s.num_triangles());
  for (std::size_t k = 0; k < s.triangles.size(); ++k)
    EXPECT_EQ(u.triangles[s.triangles.size() + k], s.triangles[k] + static_cast<int>(s.num_nodes()));
  EXPECT_THROW(mesh::disjoint_union({}), mesh::MeshError);
  EXPECT_THROW(mesh::disjoint_union({s, mesh::quadratic_sphere(s, 1.0)}), mesh::MeshError);
}

TEST(TwoSurfaces, SpheresAlongTheirLineOfCentresAgainstExactSeries)
{
  // The series first: 0.645 at contact (Stimson & Jeffery's limit), 1 - 3a/(4d) far away.
  EXPECT_NEAR(stimson_jeffery_drag(1.0001), 0.645, 1e-3);
  EXPECT_NEAR(stimson_jeffery_drag(100.0), 1 - 0.75 / 100, 1e-4);
  // icosphere:320 spheres, the run's quadrature (vertex far rule, blended near set).
  // Moving together (Stimson & Jeffery) the error is -0.34 % from a gap of 1.09 a down to
  // a quarter of an element edge (0.075 a); moving towards each other (Maude 1961, with
  // lubrication in the gap) -1.0 % at gap 1.09 a and -2.5 % at 0.255 a, and -16 % at a
  // quarter edge, where the gap's load is not resolved (bench/two_sphere_drag,
  // docs/two_surfaces.md).
  const auto m = mesh::icosphere(2);
  fluid::StokesletOptions o;
  o.far_rule = fluid::FarRule::vertex;
  o.correction_blend = 0.5;
  const double edge = mesh::mean_edge_length(m);
  for (double d : {1.5438, 1.1275, 1 + edge / 8})
  {
    double asym = 0;
    const auto r = two_sphere_drag(m, d, o, &asym);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(asym, 1e-8) << "the two spheres' drags differ";
    EXPECT_NEAR(r.lambda / stimson_jeffery_drag(d), 1.0, 1e-2) << "together, d/a = " << d;
  }
  for (double d : {1.5438, 1.1275})
  {
    double asym = 0;
    const auto r = two_sphere_drag(m, d, o, &asym, true);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(asym, 1e-8) << "the two spheres' drags differ";
    EXPECT_NEAR(r.lambda / approaching_spheres_drag(d), 1.0, d > 1.5 ? 2.5e-2 : 5e-2)
        << "approaching, d/a = " << d;
  }
  // The series' own limits: far apart 1 + 3a/(4d), at contact the lubrication a/(2 gap).
  EXPECT_NEAR(approaching_spheres_drag(100.0), 1 + 0.75 / 100, 1e-4);
  EXPECT_NEAR(approaching_spheres_drag(1.001) / (1 / (2 * 0.002)), 1.0, 0.03);
}

TEST(TwoSurfaces, PointDipoleIsTheLimitOfTwoOppositeForces)
{
  // Forces +f at c + e e_k and -f at c - e e_k: D_jk = 2 e f_j; their Stokeslets (an
  // independent route, no derivative) tend to point_dipole_velocity as e -> 0, with an
  // O(e^2) error.
  const numerics::Vec3 c{0.2, -0.1, 0.4}, x{1.5, 0.7, -2.0}, f{0.3, -0.8, 0.5};
  auto stokeslet_velocity = [](const numerics::Vec3& r, const numerics::Vec3& F) {
    const double n = numerics::norm(r), rf = numerics::dot(r, F);
    numerics::Vec3 u;
    for (int i = 0; i < 3; ++i)
      u[i] = -1.0 / (8 * M_PI) * (F[i] / n + r[i] * rf / (n * n * n));
    return u;
  };
  for (int k = 0; k < 3; ++k)
  {
    const double e = 1e-4;
    std::array<double, 9> D{};
    for (int j = 0; j < 3; ++j)
      D[3 * j + k] = 2 * e * f[j];
    numerics::Vec3 cp = c, cm = c, mf{-f[0], -f[1], -f[2]};
    cp[k] += e, cm[k] -= e;
    const auto up = stokeslet_velocity(numerics::sub(x, cp), f);
    const auto um = stokeslet_velocity(numerics::sub(x, cm), mf);
    const auto u = fluid::point_dipole_velocity(D, c, x, 1.0);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(u[i], up[i] + um[i], 1e-6 * std::abs(u[i]) + 1e-14) << "arm " << k << " component " << i;
  }
  EXPECT_THROW(fluid::point_dipole_velocity({}, c, c, 1.0), std::invalid_argument);
}
