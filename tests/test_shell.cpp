// Shell wall of the capsule (forms/shell/mitc3_capsule.py): rigid motions give no load,
// and the thin limit is the Hooke membrane (the paper's alpha -> 0, Sec. II.A).
#include "mesh/sphere_mesh.h"
#include "wall/membrane_wall.h"
#include "wall/shell_wall.h"

#include <cmath>
#include <gtest/gtest.h>

using namespace capsule;

namespace
{
double max_abs(const std::vector<double>& v)
{
  double m = 0;
  for (double x : v)
    m = std::max(m, std::abs(x));
  return m;
}
} // namespace

TEST(ShellWall, RigidRotationInSmallStepsGivesNoLoad)
{
  // 40 degrees about an oblique axis in 1-degree steps, as the flow would apply it; the
  // nodal directors follow through accept(). q must vanish against the load scale of a
  // 1 % stretch, 0.01 G_s / ell.
  auto m = mesh::icosphere(2);
  const std::size_t n = m.num_nodes();
  const double G = 100.0, h = 0.01, G_s = G * h;
  wall::ShellWall w(m, G, h);
  const double k[3] = {1 / std::sqrt(3.0), 1 / std::sqrt(3.0), 1 / std::sqrt(3.0)};
  std::vector<double> x(3 * n), q(3 * n);
  for (int step = 1; step <= 40; ++step)
  {
    const double ang = step * M_PI / 180, c = std::cos(ang), s = std::sin(ang);
    for (std::size_t i = 0; i < n; ++i)
    {
      const double* p = &m.x[3 * i];
      double kd = k[0] * p[0] + k[1] * p[1] + k[2] * p[2];
      double kx[3] = {k[1] * p[2] - k[2] * p[1], k[2] * p[0] - k[0] * p[2],
                      k[0] * p[1] - k[1] * p[0]};
      for (int d = 0; d < 3; ++d)
        x[3 * i + d] = p[d] * c + kx[d] * s + k[d] * kd * (1 - c) + 0.01 * step;
    }
    w.load(x, q);
    w.accept();
  }
  EXPECT_LT(max_abs(q), 1e-6 * 0.01 * G_s);
  // Modified Newton (the factored matrix is reused while each iteration cuts the
  // residual by 5 or more): few iterations per step, and far fewer factorizations
  // than steps.
  EXPECT_LE(w.last_newton_iterations(), 6);
  EXPECT_LT(w.diagnostics().at("shell_factorizations"), 20);
}

TEST(ShellWall, ThinLimitIsTheHookeMembrane)
{
  // Uniform inflation lambda = 1.05: the shell load tends to the Hooke membrane load of
  // the same G_s = G h as alpha -> 0; the difference is the bending part, O(alpha^2).
  auto m = mesh::icosphere(3);
  const std::size_t n = m.num_nodes();
  std::vector<double> x(m.x), qm(3 * n), qs(3 * n);
  for (double& v : x)
    v *= 1.05;
  const double G_s = 1.0;
  wall::MembraneWall mem(m, "hooke", G_s);
  mem.load(x, qm);
  double prev = INFINITY;
  for (double alpha : {0.04, 0.02, 0.01})
  {
    wall::ShellWall sh(m, G_s / alpha, alpha);
    sh.load(x, qs);
    double diff = 0;
    for (std::size_t k = 0; k < 3 * n; ++k)
      diff = std::max(diff, std::abs(qs[k] - qm[k]));
    diff /= max_abs(qm);
    std::printf("alpha = %.3f: max |q_shell - q_membrane| / max |q_membrane| = %.3e\n", alpha,
                diff);
    EXPECT_LT(diff, 2 * alpha * alpha);
    EXPECT_LT(diff, prev);
    prev = diff;
  }
}
