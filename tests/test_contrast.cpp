// The viscosity-contrast solve (driver/contrast_solve.h) against the closed form for a
// spherical capsule at rest in simple shear (no load): the rigid rotation passes through
// unchanged and the strain part is slowed to 5/(3 + 2 lambda) E x, the surface velocity
// of a spherical drop of viscosity ratio lambda with no traction jump (Taylor 1932;
// Rallison 1984, Annu. Rev. Fluid Mech. 16, Sec. 3: the initial deformation rate of a
// drop in a straining flow carries 5/(2 lambda + 3)). It follows from the double layer's
// eigenvalues on the sphere (tests/test_double_layer.cpp): -4 pi for rigid fields,
// -4 pi/5 for E x.
#include "driver/contrast_solve.h"
#include "mesh/mesh_source.h"
#include "mesh/sphere_mesh.h"
#include "numerics/vec3.h"

#include <cmath>
#include <gtest/gtest.h>
#include <vector>

using namespace capsule;

namespace
{
/// Max |u - u_exact| / max |u_exact| for the shear u_inf = (y, 0, 0) on icosphere(level).
double shear_error(int level, double lambda, double* flux_rel = nullptr, int* its = nullptr,
                   int order = 1)
{
  static const char* spec[] = {"icosphere:20", "icosphere:80", "icosphere:320", "icosphere:1280"};
  auto m = order == 1 ? mesh::icosphere(level, 1.0) : mesh::load_surface_mesh(spec[level], 1.0, ".", 2);
  const std::size_t n = m.num_nodes();
  std::vector<double> b(3 * n), u(3 * n), exact(3 * n);
  const double c = 5 / (3 + 2 * lambda);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double x = m.x[3 * i], y = m.x[3 * i + 1];
    b[3 * i] = y; // rotation (y/2, -x/2, 0) + strain (y/2, x/2, 0)
    exact[3 * i] = 0.5 * y + c * 0.5 * y;
    exact[3 * i + 1] = -0.5 * x + c * 0.5 * x;
  }
  fluid::StokesletOptions fopt;
  if (order == 2)
    fopt.far_rule = fluid::FarRule::dunavant6; // the P2 default (capsule run)
  driver::ContrastSolver s(lambda, 1e-10, fopt, 1, m.nodes_per_triangle());
  s.solve(m.x, m.triangles, b, u);
  double err = 0, scale = 0, flux = 0;
  for (std::size_t i = 0; i < 3 * n; ++i)
  {
    err = std::max(err, std::abs(u[i] - exact[i]));
    scale = std::max(scale, std::abs(exact[i]));
  }
  for (std::size_t i = 0; i < n; ++i)
    flux += u[3 * i] * m.x[3 * i] + u[3 * i + 1] * m.x[3 * i + 1] + u[3 * i + 2] * m.x[3 * i + 2];
  if (flux_rel)
    *flux_rel = std::abs(flux) / double(n);
  if (its)
    *its = s.iterations_max;
  return err / scale;
}
} // namespace

TEST(ContrastSolve, SphereInShearMatchesTheDropSolutionAtSecondOrder)
{
  for (double lambda : {0.05, 0.2, 5.0, 20.0})
  {
    int its = 0;
    const double e1 = shear_error(2, lambda), e2 = shear_error(3, lambda, nullptr, &its);
    std::printf("ContrastSolve: lambda = %g: error %.3e (320), %.3e (1280), order %.2f, "
                "%d GMRES iterations\n", lambda, e1, e2, std::log(e1 / e2) / std::log(2.0), its);
    EXPECT_LT(e2, 2e-2) << lambda;
    EXPECT_GT(std::log(e1 / e2) / std::log(2.0), 1.7) << lambda;
  }
}

TEST(ContrastSolve, LambdaOneIsTheRightHandSide)
{
  // kappa = 0: the operator is the identity and u = b.
  EXPECT_LT(shear_error(2, 1.0), 1e-12); // the strain factor 5/5 = 1: u = u_inf
}

TEST(ContrastSolve, MeasuredErrorsAndIterations)
{
  // Measured (icosphere 320 -> 1280, rtol 1e-10): lambda 0.05: 1.4e-2 -> 3.4e-3 (order
  // 2.04, 7 iterations); 0.2: 1.0e-2 -> 2.4e-3 (2.06, 6); 5: 5.7e-3 -> 1.3e-3 (2.14, 7);
  // 20: 3.0e-3 -> 6.8e-4 (2.16, 8). Few iterations: the operator's spectrum on the
  // undeformed sphere is a handful of clustered eigenvalues.
  int its = 0;
  shear_error(3, 20.0, nullptr, &its);
  EXPECT_LE(its, 20);
}

TEST(ContrastSolve, CurvedP2SphereMatchesTheDropSolutionAtFourthOrder)
{
  for (double lambda : {0.2, 5.0})
  {
    const double e1 = shear_error(1, lambda, nullptr, nullptr, 2); // P2 icosphere:80
    const double e2 = shear_error(2, lambda, nullptr, nullptr, 2); // P2 icosphere:320
    const double p = std::log(e1 / e2) / std::log(0.5803 / 0.2983);
    std::printf("ContrastSolve P2: lambda = %g: error %.3e (80), %.3e (320), order %.2f\n",
                lambda, e1, e2, p);
    EXPECT_LT(e2, 2e-3) << lambda;
    EXPECT_GT(p, 3.3) << lambda;
  }
}

TEST(ContrastSolve, TheSolutionKeepsTheVolume)
{
  // A right-hand side with a volume flux (a uniform expansion u = x, which an
  // incompressible inner liquid cannot follow): the solution's discrete volume rate
  // dV/dt = sum over flat triangles of A_e n_e . (u_a + u_b + u_c)/3 is zero, whatever
  // the flux of the right-hand side (without the flux removal it would be 1/lambda of it).
  auto m = mesh::icosphere(2, 1.0);
  const std::size_t n = m.num_nodes();
  std::vector<double> b(m.x.begin(), m.x.end()), u(3 * n);
  fluid::StokesletOptions fopt;
  driver::ContrastSolver s(0.2, 1e-10, fopt, 1);
  s.solve(m.x, m.triangles, b, u);
  auto rate = [&](const std::vector<double>& v)
  {
    double r = 0;
    for (std::size_t e = 0; e < m.num_triangles(); ++e)
    {
      const auto* t = &m.triangles[3 * e];
      const auto c = numerics::triangle_normal(m.x, t[0], t[1], t[2]); // 2 A n
      for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 3; ++d)
          r += c[d] / 6 * v[3 * t[k] + d];
    }
    return r;
  };
  EXPECT_GT(rate(b), 10.0); // 4 pi for the sphere
  EXPECT_LT(std::abs(rate(u)), 1e-10 * rate(b));
}

TEST(ContrastSolve, ARightHandSideInTheSpanOfThePreviousOnesNeedsNoIterations)
{
  // The first guess (Fischer 1998): the combination of the stored solutions that fits the
  // right-hand side best. On an unchanged shape, a right-hand side that is a combination
  // of earlier ones is then solved by the guess alone; a new direction still needs GMRES,
  // and gives the same solution as a solve from scratch.
  auto m = mesh::icosphere(2, 1.0);
  const std::size_t n = m.num_nodes();
  std::vector<double> b1(3 * n), b2(3 * n), b3(3 * n), b4(3 * n), u(3 * n), fresh(3 * n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double x = m.x[3 * i], y = m.x[3 * i + 1], z = m.x[3 * i + 2];
    b1[3 * i] = y;                              // shear
    b2[3 * i] = x, b2[3 * i + 1] = -y;          // planar extension
    b3[3 * i] = 0.7 * y + 0.2 * x, b3[3 * i + 1] = -0.2 * y; // 0.7 b1 + 0.2 b2
    b4[3 * i + 2] = x * y;                      // none of them
    (void)z;
  }
  fluid::StokesletOptions fopt;
  driver::ContrastSolver s(0.2, 1e-8, fopt, 1);
  s.solve(m.x, m.triangles, b1, u);
  const long after1 = s.iterations;
  EXPECT_GT(after1, 2) << "the first solve starts from the right-hand side";
  s.solve(m.x, m.triangles, b2, u);
  const long after2 = s.iterations;
  EXPECT_GT(after2 - after1, 2) << "a new direction needs iterations";
  s.solve(m.x, m.triangles, b3, u);
  EXPECT_LE(s.iterations - after2, 1) << "b3 = 0.7 b1 + 0.2 b2: the first guess solves it";
  s.solve(m.x, m.triangles, b4, u);
  driver::ContrastSolver f(0.2, 1e-8, fopt, 1);
  f.solve(m.x, m.triangles, b4, fresh);
  double diff = 0, scale = 0;
  for (std::size_t i = 0; i < 3 * n; ++i)
    diff = std::max(diff, std::abs(u[i] - fresh[i])), scale = std::max(scale, std::abs(fresh[i]));
  EXPECT_LT(diff, 1e-6 * scale) << "the same solution as from scratch";
  EXPECT_LE(s.previous_solutions.size(), driver::ContrastSolver::projection_depth);
}
