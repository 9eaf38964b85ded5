// Membrane laws (forms/laws/*.py) assembled by DOLFINx: rigid motions give no load,
// uniform inflation gives the law's analytic isotropic tension (Laplace's law).
#include "mesh/sphere_mesh.h"
#include "wall/membrane_law_registry.h"
#include "wall/membrane_wall.h"

#include <cmath>
#include <span>
#include <gtest/gtest.h>

using namespace capsule;

namespace
{
/// Cauchy tension of a uniform inflation with stretch lambda (lambda_1 = lambda_2),
/// from each law's strain energy (see forms/laws/):
///   Hooke (nu_s = 1/2):  tau = 3 G_s (lambda^2 - 1)
///   neo-Hookean:         tau = G_s (1 - lambda^-6)
///   Skalak:              tau = G_s ((lambda^2 - 1) + C lambda^2 (lambda^4 - 1))
/// (Barthes-Biesel, Diaz & Dhenin 2002, J. Fluid Mech. 460, Eq. 2.6-2.8; tau_1 =
/// (1/lambda_2) dW/dlambda_1.)
double isotropic_tension(const std::string& law, double lambda, double G_s, double C = 1)
{
  double l2 = lambda * lambda;
  if (law == "hooke")
    return 3 * G_s * (l2 - 1);
  if (law == "neo_hookean")
    return G_s * (1 - 1 / (l2 * l2 * l2));
  if (law == "skalak")
    return G_s * ((l2 - 1) + C * l2 * (l2 * l2 - 1));
  throw std::invalid_argument("no analytic tension for law " + law);
}

const char* kLaws[] = {"hooke", "neo_hookean", "skalak"};
} // namespace

TEST(MembraneLaws, RegistryHasTheThreeLaws)
{
  for (auto* l : kLaws)
    EXPECT_NO_THROW(wall::find_membrane_law(l));
  EXPECT_THROW(wall::find_membrane_law("mooney"), std::invalid_argument);
}

namespace
{
/// Every law on mesh @p m moved rigidly (Rodrigues, 40 degrees about an oblique axis,
/// plus a translation): the nodal load must vanish against the load scale of a 1 %
/// strain, G_s * 0.01 / ell = 0.02.
void expect_rigid_motion_gives_zero_load(const mesh::SurfaceMesh& m)
{
  const std::size_t n = m.num_nodes();
  const double ang = 40 * M_PI / 180, k[3] = {1 / std::sqrt(3.0), 1 / std::sqrt(3.0), 1 / std::sqrt(3.0)};
  const double c = std::cos(ang), s = std::sin(ang);
  std::vector<double> x(3 * n), q(3 * n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double* p = &m.x[3 * i];
    double kd = k[0] * p[0] + k[1] * p[1] + k[2] * p[2];
    double kx[3] = {k[1] * p[2] - k[2] * p[1], k[2] * p[0] - k[0] * p[2], k[0] * p[1] - k[1] * p[0]};
    for (int d = 0; d < 3; ++d)
      x[3 * i + d] = p[d] * c + kx[d] * s + k[d] * kd * (1 - c) + 0.3 * (d + 1);
  }
  for (auto* law : kLaws)
  {
    wall::MembraneWall w(m, law, 2.0);
    w.load(x, q);
    double qmax = 0;
    for (double v : q)
      qmax = std::max(qmax, std::abs(v));
    EXPECT_LT(qmax, 1e-10) << law << " (order " << m.order << ")";
  }
}
} // namespace

TEST(MembraneLaws, RigidMotionGivesZeroLoad)
{
  expect_rigid_motion_gives_zero_load(mesh::icosphere(3));
}

/// int q . y dS over the deformed flat triangles, P1 mass matrix A/12 (1 + delta_ij).
double load_work(const mesh::SurfaceMesh& m, std::span<const double> x,
                 std::span<const double> q, std::span<const double> y)
{
  double w = 0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t)
  {
    const auto* v = &m.triangles[3 * t];
    double a[3], b[3];
    for (int d = 0; d < 3; ++d)
      a[d] = x[3 * v[1] + d] - x[3 * v[0] + d], b[d] = x[3 * v[2] + d] - x[3 * v[0] + d];
    double area = 0.5 * std::sqrt(std::pow(a[1] * b[2] - a[2] * b[1], 2)
                                  + std::pow(a[2] * b[0] - a[0] * b[2], 2)
                                  + std::pow(a[0] * b[1] - a[1] * b[0], 2));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int d = 0; d < 3; ++d)
          w += area / 12 * (1 + (i == j)) * q[3 * v[i] + d] * y[3 * v[j] + d];
  }
  return w;
}

TEST(MembraneLaws, InflationGivesAnalyticTensionAndLaplaceLoad)
{
  const double G_s = 1.5, lambda = 1.1;
  for (auto* law : kLaws)
  {
    std::vector<double> h, mean_err;
    double prev_tangential = INFINITY;
    for (int level : {2, 3, 4})
    {
      auto m = mesh::icosphere(level);
      const std::size_t n = m.num_nodes();
      std::vector<double> x(m.x), q(3 * n);
      for (double& v : x)
        v *= lambda;
      wall::MembraneWall w(m, law, G_s);
      w.load(x, q);
      const double tau = isotropic_tension(law, lambda, G_s);
      // Every flat triangle is stretched by exactly lambda: tensions exact up to the
      // sqrt(round-off) ~ 1e-8 of the principal values at a double root.
      for (double t : w.principal_tensions())
        ASSERT_NEAR(t, tau, 1e-7 * tau) << law;
      // Virtual work of the radial virtual displacement y = x: the discrete energy of
      // the scaled polyhedron is W(lambda) A_0, so int q.x dS = lambda dW/dlambda A_0
      // = 2 tau A exactly (A = deformed polyhedron area).
      double area = lambda * lambda * mesh::surface_area(m);
      EXPECT_NEAR(load_work(m, x, q, x), 2 * tau * area, 1e-9 * tau * area) << law;
      // Laplace's law q = 2 tau / (lambda a) n: the node mean of q.n converges as dx^2;
      // pointwise the P1 (cotangent-type) load keeps an O(1) error at the 12 valence-5
      // nodes (cf. Xu 2004, Math. Comp. 73: no pointwise convergence on irregular
      // vertices), so the test uses the mean and the tangential part.
      const double qn_exact = 2 * tau / lambda;
      double mean = 0, tangential = 0;
      for (std::size_t i = 0; i < n; ++i)
      {
        const double* p = &m.x[3 * i]; // unit normal of the sphere at node i
        double qn = q[3 * i] * p[0] + q[3 * i + 1] * p[1] + q[3 * i + 2] * p[2];
        double q2 = q[3 * i] * q[3 * i] + q[3 * i + 1] * q[3 * i + 1] + q[3 * i + 2] * q[3 * i + 2];
        mean += qn / n;
        tangential = std::max(tangential, std::sqrt(std::max(0.0, q2 - qn * qn)) / qn_exact);
      }
      h.push_back(mesh::table1_mesh_size(m));
      mean_err.push_back(std::abs(mean - qn_exact) / qn_exact);
      std::printf("%-12s N_E = %5zu: mean q.n rel. error %.3e, max tangential %.3e\n", law,
                  m.num_triangles(), mean_err.back(), tangential);
      EXPECT_LT(tangential, prev_tangential) << law;
      prev_tangential = tangential;
    }
    double order = std::log(mean_err[1] / mean_err[2]) / std::log(h[1] / h[2]);
    EXPECT_GT(order, 1.8) << law;
    EXPECT_LT(mean_err[2], 3e-3) << law;
  }
}

// The comparison variant of forms/laws/neo_hookean_current_area.py (the load of codes that
// weight the nodal force by the current area, docs/accuracy.md): under a uniform
// inflation by lambda every triangle has J = lambda^2, so its load is exactly lambda^2
// times the neo-Hookean one, node by node, with the same tensions.
TEST(MembraneLaws, CurrentAreaVariantIsTheNeoHookeanLoadTimesJ)
{
  auto m = mesh::icosphere(2);
  const double lambda = 1.1;
  std::vector<double> x(m.x), q_nh(x.size()), q_ca(x.size());
  for (double& v : x)
    v *= lambda;
  wall::MembraneWall nh(m, "neo_hookean", 1.0), ca(m, "neo_hookean_current_area", 1.0);
  nh.load(x, q_nh);
  ca.load(x, q_ca);
  double qmax = 0;
  for (double v : q_nh)
    qmax = std::max(qmax, std::abs(v));
  for (std::size_t i = 0; i < x.size(); ++i)
    ASSERT_NEAR(q_ca[i], lambda * lambda * q_nh[i], 1e-9 * qmax) << i;
  EXPECT_NEAR(ca.principal_tensions()[0], nh.principal_tensions()[0], 1e-12);
}

TEST(MembraneLaws, SkalakParameterChangesTensionAndUnknownParameterIsAnError)
{
  auto m = mesh::icosphere(2);
  std::vector<double> x(m.x), q(x.size());
  for (double& v : x)
    v *= 1.05;
  wall::MembraneWall w(m, "skalak", 1.0, {{"C", 3.0}});
  w.load(x, q);
  EXPECT_NEAR(w.principal_tensions()[0], isotropic_tension("skalak", 1.05, 1.0, 3.0), 1e-7);
  EXPECT_THROW(wall::MembraneWall(m, "hooke", 1.0, {{"C", 3.0}}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// The same laws on curved six-node (P2) triangles: forms/laws/*.py compiled a second time
// with a P2 coordinate element and P2 displacement (the *_p2 forms).

TEST(MembraneLawsP2, RigidMotionGivesZeroLoad)
{
  expect_rigid_motion_gives_zero_load(mesh::quadratic_sphere(mesh::icosphere(2)));
}

TEST(MembraneLawsP2, InflationGivesAnalyticTensionAndLaplaceLoadPointwise)
{
  // Scaling the curved mesh by lambda stretches every point by exactly lambda: the
  // tensions are the analytic isotropic ones. The nodal load converges to Laplace's
  // q = 2 tau / (lambda a) n pointwise at every node, valence-5 vertices and mid-edge
  // nodes included (the P1 load keeps an O(1) error, 34 %, at the valence-5 nodes).
  const double G_s = 1.5, lambda = 1.1;
  for (auto* law : kLaws)
  {
    std::vector<double> h, err;
    for (int level : {1, 2, 3})
    {
      auto flat = mesh::icosphere(level);
      auto m = mesh::quadratic_sphere(flat);
      const std::size_t n = m.num_nodes();
      std::vector<double> x(m.x), q(3 * n);
      for (double& v : x)
        v *= lambda;
      wall::MembraneWall w(m, law, G_s);
      w.load(x, q);
      const double tau = isotropic_tension(law, lambda, G_s);
      for (double t : w.principal_tensions())
        ASSERT_NEAR(t, tau, 1e-7 * tau) << law;
      const double qn_exact = 2 * tau / lambda;
      double e = 0;
      for (std::size_t i = 0; i < n; ++i)
      {
        const double* p = &m.x[3 * i]; // unit normal of the sphere at node i
        for (int d = 0; d < 3; ++d)
          e = std::max(e, std::abs(q[3 * i + d] - qn_exact * p[d]) / qn_exact);
      }
      h.push_back(mesh::table1_mesh_size(flat));
      err.push_back(e);
      std::printf("%-12s P2 N_E = %5zu: max |q - q_Laplace| / |q_Laplace| = %.3e\n", law,
                  m.num_triangles(), e);
    }
    const double order = std::log(err[1] / err[2]) / std::log(h[1] / h[2]);
    std::printf("%-12s P2 pointwise order %.2f\n", law, order);
    // Measured: 0.159, 0.048, 0.0137 at N_E = 80, 320, 1280 (order 1.84), every law;
    // the curvature of the curved P2 surface is O(dx) pointwise, O(dx^2) weakly.
    EXPECT_GT(order, 1.7) << law;
    EXPECT_LT(err[2], 2e-2) << law;
  }
}

// The load's tangent (issue 37): for every law, P1 and curved P2, at a deformed state
// (a stretched, wavy sphere), K dx from MembraneWall::apply_tangent against central
// differences of load() along dx, (q(x + e dx) - q(x - e dx)) / 2e with e = 1e-5 (its
// error: e^2 times the third derivative, and the mass CG's 1e-13 over e); and a rigid
// translation changes no load (to 1e-9 of q; with the Helfrich energy, whose Hessian is
// central differences of its exact gradient inside the tangent, to 1e-7). The
// neo-Hookean law with a Helfrich energy too (kappa 0.05, c0 0.5).
TEST(MembraneTangent, MatchesFiniteDifferencesOfTheLoad)
{
  const mesh::SurfaceMesh meshes[] = {mesh::icosphere(2), mesh::quadratic_sphere(mesh::icosphere(1))};
  for (const auto& m : meshes)
    for (const char* law : {"hooke", "neo_hookean", "skalak", "surface_tension", "neo_hookean+helfrich"})
    {
      const std::size_t n = m.num_nodes();
      std::vector<double> x(3 * n), dx(3 * n), q(3 * n), qp(3 * n), qm(3 * n), dq(3 * n);
      for (std::size_t i = 0; i < n; ++i)
      {
        const double* p = &m.x[3 * i];
        const double wave = 0.03 * std::sin(3 * p[0] + 2 * p[1]) * std::cos(2 * p[2]);
        x[3 * i] = 1.2 * p[0] * (1 + wave), x[3 * i + 1] = 0.9 * p[1] * (1 + wave),
        x[3 * i + 2] = p[2] / 1.08 * (1 + wave);
        for (int d = 0; d < 3; ++d)
          dx[3 * i + d] = std::cos(1.7 * i + d) * (0.5 + p[d] * p[d]);
      }
      const std::string name(law);
      const bool helfrich = name.find("+helfrich") != std::string::npos;
      wall::MembraneWall w(m, helfrich ? name.substr(0, name.find('+')) : name, 2.0, {},
                           helfrich ? std::optional<wall::MembraneBending>({0.05, 0.5})
                                    : std::nullopt);
      ASSERT_TRUE(w.has_tangent());
      const double e = 1e-5;
      std::vector<double> xp = x, xm = x;
      for (std::size_t k = 0; k < 3 * n; ++k)
        xp[k] += e * dx[k], xm[k] -= e * dx[k];
      w.load(xp, qp);
      w.load(xm, qm);
      w.load(x, q);
      w.apply_tangent(dx, dq);
      double err = 0, ref = 0, qn = 0;
      for (std::size_t k = 0; k < 3 * n; ++k)
      {
        const double fd = (qp[k] - qm[k]) / (2 * e);
        err = std::max(err, std::abs(dq[k] - fd));
        ref = std::max(ref, std::abs(fd));
        qn = std::max(qn, std::abs(q[k]));
      }
      std::printf("%s P%d: |K dx - FD| / |FD| = %.2e (|FD| %.3g, |q| %.3g)\n", law, m.order,
                  err / ref, ref, qn);
      EXPECT_LT(err / ref, 1e-6) << law << " P" << m.order;
      std::vector<double> shift(3 * n);
      for (std::size_t i = 0; i < n; ++i)
        shift[3 * i] = 1, shift[3 * i + 1] = -0.5, shift[3 * i + 2] = 0.25;
      w.apply_tangent(shift, dq);
      double dmax = 0;
      for (double v : dq)
        dmax = std::max(dmax, std::abs(v));
      // The Helfrich Hessian by differences carries their rounding (measured 1.6e-9 of q)
      EXPECT_LT(dmax, (helfrich ? 1e-7 : 1e-9) * qn) << law << " P" << m.order << ": a translation changed the load by " << dmax << " of " << qn;
    }
}
