// Shell wall of the capsule (forms/shell/mitc3_capsule.py and dl_capsule.py, both
// tyings): rigid motions give no load,
// the thin limit is the Hooke membrane (the paper's alpha -> 0, Sec. II.A), and the
// condensation of the tying fields solves the saddle-point system exactly.
#include "mesh/sphere_mesh.h"
#include "wall/membrane_wall.h"
#include "wall/nodal_frames.h"
#include "wall/shell_wall.h"
#include "wall/tying_condensation.h"

#include <Eigen/Dense>
#include <petscksp.h>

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
  for (auto tying : {wall::ShellTying::mitc3, wall::ShellTying::duran_liberman})
  {
  SCOPED_TRACE(tying == wall::ShellTying::mitc3 ? "mitc3" : "duran_liberman");
  wall::ShellWall w(m, G, h, 0.5, 5.0 / 6.0, 1.0, tying);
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
  // residual by 5 or more): few iterations per step. With the tangent frames
  // transported with the directors, the factorization of the first step serves the
  // whole rotation (with frames rebuilt from the coordinate axes it was refactored
  // whenever a node's frame jumped: 13 of 40 steps).
  EXPECT_LE(w.last_newton_iterations(), 6);
  // Measured: 1-3 factorizations (MITC3), 4 (Duran-Liberman: the mid-edge directors
  // are retracted to their shorter reference length, the Newton contraction is slower).
  EXPECT_LE(w.diagnostics().at("shell_factorizations"),
            tying == wall::ShellTying::mitc3 ? 3 : 4);
  // A rigidly rotated, unstrained wall is a strict minimum of its director energy: the
  // condensed director Hessian is positive definite at every factorization.
  EXPECT_EQ(w.diagnostics().at("shell_negative_pivots_max"), 0);
  EXPECT_EQ(w.diagnostics().at("shell_saddle_factorizations"), 0);
  }
}

TEST(NodalFrames, TransportedFramesFollowTheDirectorsSmoothly)
{
  // A director turning through the plane where tangent_frames switches its reference
  // axis (|d_y| = |d_z|): the axis-based frame jumps there, the transported one turns
  // by the director's own small angle.
  std::vector<double> d0{0.9, 0.3 * std::cos(0.7), 0.3 * std::sin(0.7)};
  auto unit = [](std::vector<double> v)
  {
    double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (double& c : v)
      c /= l;
    return v;
  };
  d0 = unit(d0);
  auto f = wall::tangent_frames(d0);
  double worst_jump_axis = 0, worst_jump_transport = 0;
  for (int k = 1; k <= 40; ++k)
  {
    const double a = 0.7 + 0.005 * k; // passes pi/4 = 0.785
    auto d1 = unit({0.9, 0.3 * std::cos(a), 0.3 * std::sin(a)});
    auto ft = wall::transport_frames(f, d0, d1);
    auto fa0 = wall::tangent_frames(d0), fa1 = wall::tangent_frames(d1);
    double jt = 0, ja = 0, ortho = 0;
    for (int c = 0; c < 6; ++c)
    {
      jt = std::max(jt, std::abs(ft[c] - f[c]));
      ja = std::max(ja, std::abs(fa1[c] - fa0[c]));
    }
    for (int m = 0; m < 2; ++m)
    {
      double dot = 0, len = 0;
      for (int c = 0; c < 3; ++c)
        dot += ft[3 * m + c] * d1[c], len += ft[3 * m + c] * ft[3 * m + c];
      ortho = std::max({ortho, std::abs(dot), std::abs(len - 1)});
    }
    double t12 = ft[0] * ft[3] + ft[1] * ft[4] + ft[2] * ft[5];
    EXPECT_LT(std::max(ortho, std::abs(t12)), 1e-14);
    worst_jump_transport = std::max(worst_jump_transport, jt);
    worst_jump_axis = std::max(worst_jump_axis, ja);
    f = ft, d0 = d1;
  }
  EXPECT_LT(worst_jump_transport, 0.01); // the director turns by ~0.0015 per step
  EXPECT_GT(worst_jump_axis, 0.5);       // the axis-based frame jumps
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
  for (auto tying : {wall::ShellTying::mitc3, wall::ShellTying::duran_liberman})
  {
  double prev = INFINITY;
  for (double alpha : {0.04, 0.02, 0.01})
  {
    wall::ShellWall sh(m, G_s / alpha, alpha, 0.5, 5.0 / 6.0, 1.0, tying);
    sh.load(x, qs);
    double diff = 0;
    for (std::size_t k = 0; k < 3 * n; ++k)
      diff = std::max(diff, std::abs(qs[k] - qm[k]));
    diff /= max_abs(qm);
    std::printf("%s alpha = %.3f: max |q_shell - q_membrane| / max |q_membrane| = %.3e\n",
                sh.name().c_str(), alpha, diff);
    EXPECT_LT(diff, 2 * alpha * alpha);
    EXPECT_LT(diff, prev);
    prev = diff;
  }
  }
}

namespace
{
/// The saddle-point matrix [[K, 0, C^T], [0, A, D], [C, D, 0]] with n rotations and m
/// edges, ordered (t, g, p) interleaved to exercise the index sets: K and A SPD
/// (diagonally dominant), D diagonal, C sparse. @p tg couples t and g (not allowed).
Mat tying_matrix(int n, int m, std::vector<PetscInt>& t, std::vector<PetscInt>& g,
                 std::vector<PetscInt>& p, double tg = 0)
{
  const int N = n + 2 * m;
  t.clear(), g.clear(), p.clear();
  // Unknown order: g0 t0 p0 g1 t1 p1 ... then the remaining t.
  for (int k = 0, idx = 0; k < std::max(n, m); ++k)
  {
    if (k < m)
      g.push_back(idx++);
    if (k < n)
      t.push_back(idx++);
    if (k < m)
      p.push_back(idx++);
  }
  Mat J;
  MatCreateSeqAIJ(PETSC_COMM_SELF, N, N, 16, nullptr, &J);
  auto add = [&](PetscInt i, PetscInt j, double v)
  {
    MatSetValue(J, i, j, v, ADD_VALUES);
    if (i != j)
      MatSetValue(J, j, i, v, ADD_VALUES);
  };
  for (int a = 0; a < n; ++a)
  {
    add(t[a], t[a], 4.0 + 0.1 * a);
    if (a + 1 < n)
      add(t[a], t[a + 1], -1.0);
  }
  for (int e = 0; e < m; ++e)
  {
    add(g[e], g[e], 3.0 + 0.05 * e);
    if (e + 1 < m)
      add(g[e], g[e + 1], 0.7);
    add(p[e], g[e], 0.5 + 0.01 * e); // D
    add(p[e], t[e % n], 1.0);        // C
    add(p[e], t[(3 * e + 1) % n], -0.4);
  }
  if (tg != 0)
    add(t[0], g[0], tg);
  MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY);
  MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY);
  return J;
}
} // namespace

TEST(TyingCondensation, SolvesTheSaddlePointSystemLikeADirectLU)
{
  std::vector<PetscInt> t, g, p;
  Mat J = tying_matrix(12, 20, t, g, p);
  Vec r, d, dref;
  MatCreateVecs(J, &d, &r);
  VecDuplicate(d, &dref);
  PetscScalar* ra;
  VecGetArray(r, &ra);
  for (int k = 0; k < 52; ++k)
    ra[k] = std::sin(1.0 + k);
  VecRestoreArray(r, &ra);

  wall::TyingCondensation tc(t, g, p);
  tc.factor(J);
  tc.solve(r, d);
  EXPECT_EQ(tc.rotation_unknowns(), 12);

  // Independent: MUMPS LU of the whole (indefinite) matrix.
  KSP ksp;
  PC pc;
  KSPCreate(PETSC_COMM_SELF, &ksp);
  KSPSetOperators(ksp, J, J);
  KSPSetType(ksp, KSPPREONLY);
  KSPGetPC(ksp, &pc);
  PCSetType(pc, PCLU);
  PCFactorSetMatSolverType(pc, MATSOLVERMUMPS);
  KSPSolve(ksp, r, dref);
  VecAXPY(dref, -1.0, d);
  double diff = 0, scale = 0;
  VecNorm(dref, NORM_INFINITY, &diff);
  VecNorm(d, NORM_INFINITY, &scale);
  EXPECT_LT(diff, 1e-12 * scale);
  KSPDestroy(&ksp);
  VecDestroy(&r), VecDestroy(&d), VecDestroy(&dref);
  MatDestroy(&J);
}

TEST(TyingCondensation, NegativePivotsCountTheNegativeEigenvaluesOfTheCondensedMatrix)
{
  // The inertia of S = K + C^T D^-1 A D^-1 C is that of the whole matrix J minus the m
  // positive and m negative eigenvalues of its tying block [[A, D], [D, 0]] (Haynsworth):
  // counted here from the eigenvalues of the dense J, independently of MUMPS. Shifting
  // K's diagonal down by sigma makes S indefinite with more negative eigenvalues.
  const int n = 12, m = 20;
  int seen_indefinite = 0;
  for (double sigma : {0.0, 5.0, 10.0, 40.0})
  {
    std::vector<PetscInt> t, g, p;
    Mat J = tying_matrix(n, m, t, g, p);
    for (PetscInt k : t)
      MatSetValue(J, k, k, -sigma, ADD_VALUES);
    MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY);
    MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY);
    const int N = n + 2 * m;
    Eigen::MatrixXd Jd = Eigen::MatrixXd::Zero(N, N);
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j)
        MatGetValue(J, i, j, &Jd(i, j));
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Jd).eigenvalues();
    int neg = 0;
    for (int k = 0; k < N; ++k)
      neg += ev[k] < 0;
    wall::TyingCondensation tc(t, g, p);
    tc.factor(J);
    EXPECT_EQ(tc.negative_pivots(), neg - m) << "sigma = " << sigma;
    if (sigma == 0)
      EXPECT_EQ(tc.negative_pivots(), 0); // K and A SPD: S SPD
    seen_indefinite += neg - m > 0;
    MatDestroy(&J);
  }
  EXPECT_GE(seen_indefinite, 2); // the shifts did make S indefinite
}

TEST(TyingCondensation, RefusesAMatrixWithoutTheTyingStructure)
{
  std::vector<PetscInt> t, g, p;
  Mat J = tying_matrix(12, 20, t, g, p, 0.3); // rotation-strain coupling
  wall::TyingCondensation tc(t, g, p);
  EXPECT_THROW(tc.factor(J), std::runtime_error);
  MatDestroy(&J);
}

TEST(ShellWall, FailedSolveLeavesTheLastConvergedState)
{
  // A load() whose Newton fails (here: non-finite positions, as a step that blew up)
  // must leave the directors where the last converged call left them, so that the
  // integrator's retry with a smaller step starts from a sane state: the next load()
  // then equals that of a wall that never saw the failure.
  auto m = mesh::icosphere(2);
  const std::size_t n = m.num_nodes();
  std::vector<double> x1(m.x), x2(m.x), bad(m.x), qa(3 * n), qb(3 * n);
  for (std::size_t i = 0; i < n; ++i)
  {
    x1[3 * i] += 0.02 * m.x[3 * i + 1];     // a small shear
    x2[3 * i] += 0.03 * m.x[3 * i + 1];
  }
  bad[7] = std::nan("");
  for (auto tying : {wall::ShellTying::mitc3, wall::ShellTying::duran_liberman})
  {
    wall::ShellWall a(m, 100.0, 0.01, 0.5, 5.0 / 6.0, 1.0, tying);
    wall::ShellWall b(m, 100.0, 0.01, 0.5, 5.0 / 6.0, 1.0, tying);
    a.load(x1, qa);
    b.load(x1, qb);
    EXPECT_THROW(a.load(bad, qa), std::runtime_error);
    a.load(x2, qa);
    b.load(x2, qb);
    double diff = 0;
    for (std::size_t k = 0; k < 3 * n; ++k)
      diff = std::max(diff, std::abs(qa[k] - qb[k]));
    EXPECT_LT(diff, 1e-6 * max_abs(qb)) << a.name();
  }
}
