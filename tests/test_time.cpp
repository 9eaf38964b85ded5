// Time integrators on ODEs with known solutions: orders, stability intervals, error
// control and the spectral radius estimate.
#include "numerics/gmres.h"
#include "time/explicit_euler.h"
#include "time/heun.h"
#include "time/rkc.h"
#include "time/rosenbrock_w.h"

#include <array>
#include <cmath>
#include <complex>
#include <gtest/gtest.h>
#include <map>
#include <vector>

using namespace capsule::time;

namespace
{
/// dy/dt = A y, A block diagonal: a rotation (rate 1) and decays -lambda_k on the rest.
struct LinearSystem
{
  std::vector<double> decay; // -lambda_k, one per extra component
  void operator()(std::span<const double> y, std::span<double> v) const
  {
    v[0] = y[1];
    v[1] = -y[0];
    v[2] = 0;
    for (std::size_t k = 0; k < decay.size(); ++k)
      v[3 + k] = -decay[k] * y[3 + k];
  }
  std::vector<double> exact(std::span<const double> y0, double t) const
  {
    std::vector<double> y(y0.begin(), y0.end());
    y[0] = std::cos(t) * y0[0] + std::sin(t) * y0[1];
    y[1] = -std::sin(t) * y0[0] + std::cos(t) * y0[1];
    for (std::size_t k = 0; k < decay.size(); ++k)
      y[3 + k] = std::exp(-decay[k] * t) * y0[3 + k];
    return y;
  }
};

/// Max-norm error at t_end from y0 with a fixed step h.
double error_at(Integrator& integ, const LinearSystem& sys, const std::vector<double>& y0,
                double t_end, double h)
{
  VelocityFunction f = [&](std::span<const double> x, std::span<double> v) { sys(x, v); };
  std::vector<double> y = y0, v(y.size()), yn(y.size()), vn(y.size());
  const int n = int(std::lround(t_end / h));
  for (int i = 0; i < n; ++i)
  {
    f(y, v);
    integ.step(h, y, v, yn, vn, f);
    y.swap(yn);
  }
  auto ex = sys.exact(y0, t_end);
  double e = 0;
  for (std::size_t k = 0; k < y.size(); ++k)
    e = std::max(e, std::abs(y[k] - ex[k]));
  return e;
}

/// Amplification |y1/y0| of one fixed RKC step with s stages on y' = z y / h.
double rkc_amplification(int s, double z)
{
  RkcOptions o;
  o.fixed_step = 1.0;
  o.fixed_stages = s;
  Rkc rkc(o);
  VelocityFunction f = [&](std::span<const double> x, std::span<double> v)
  {
    for (std::size_t k = 0; k < x.size(); ++k)
      v[k] = z * x[k];
  };
  std::vector<double> y{1, 0, 0}, v(3), yn(3), vn(3);
  f(y, v);
  rkc.step(1.0, y, v, yn, vn, f);
  return std::abs(yn[0]);
}
} // namespace

TEST(Integrators, OrdersOnARotation)
{
  // Rotation plus a mild decay: the exact solution is known; the error ratio when h
  // halves is 2^p.
  LinearSystem sys{{2.0}};
  std::vector<double> y0{1, 0, 0, 1};
  ExplicitEuler euler;
  Heun heun;
  RkcOptions o;
  o.fixed_step = 0.05;
  Rkc rkc(o);
  for (auto [integ, order] : {std::pair<Integrator*, double>{&euler, 1.0}, {&heun, 2.0},
                              {&rkc, 2.0}})
  {
    const double e1 = error_at(*integ, sys, y0, 1.0, 0.02),
                 e2 = error_at(*integ, sys, y0, 1.0, 0.01);
    const double p = std::log2(e1 / e2);
    EXPECT_NEAR(p, order, 0.1) << integ->name() << ": errors " << e1 << ", " << e2;
    EXPECT_EQ(integ->order(), int(order));
  }
}

TEST(Rkc, RealStabilityIntervalIsTheDampedChebyshevOne)
{
  // Verwer, Hundsdorfer & Sommeijer (1990): with damping eps = 2/13 the stability
  // polynomial satisfies |R(z)| <= 1 on [-beta(s), 0], beta(s) ~ 0.653 s^2, and leaves
  // the unit band just beyond. Checked on the implemented recurrence.
  for (int s : {2, 3, 5, 10, 20, 40})
  {
    const double beta = Rkc::real_stability_interval(s);
    EXPECT_NEAR(beta / (s * s), 0.653, 0.653 * (s < 5 ? 0.5 : 0.06)) << s;
    // Stable on a grid of the claimed interval, unstable 3 % beyond it.
    for (int k = 1; k <= 200; ++k)
      ASSERT_LE(rkc_amplification(s, -beta * k / 200.0), 1.0 + 1e-12) << "s = " << s << " z = " << -beta * k / 200;
    double lo = beta, hi = 3 * beta;
    for (int it = 0; it < 60; ++it)
    {
      double mid = 0.5 * (lo + hi);
      (rkc_amplification(s, -mid) <= 1.0 ? lo : hi) = mid;
    }
    // The formula is asymptotic: the true boundary is at most 20 % beyond it for small s
    // (measured 1.02, 1.18, 1.06 for s = 2, 3, 5) and within 1 % from s = 10 on.
    EXPECT_GE(lo / beta, 1.0) << s;
    EXPECT_LE(lo / beta, s < 10 ? 1.2 : 1.01) << s;
  }
  EXPECT_EQ(Rkc::stages_for(0.1), 2);
  for (double hr : {1.0, 10.0, 100.0, 1000.0, 1e4})
  {
    const int s = Rkc::stages_for(hr);
    EXPECT_GE(Rkc::real_stability_interval(s), hr);
    EXPECT_LT(Rkc::real_stability_interval(s - 1), hr);
  }
}

TEST(Rkc, SpectralRadiusOfAStiffSystem)
{
  // Decays 1 ... 1000: the spectral radius is 1000 (the rotation contributes 1).
  std::vector<double> decay;
  for (int k = 0; k < 50; ++k)
    decay.push_back(1 + 999.0 * k / 49);
  LinearSystem sys{decay};
  std::vector<double> y(3 + decay.size(), 1.0), v(y.size());
  sys(y, v);
  Rkc rkc({});
  VelocityFunction f = [&](std::span<const double> x, std::span<double> w) { sys(x, w); };
  const double rho = rkc.estimate_spectral_radius(y, v, f);
  EXPECT_GT(rho, 0.9 * 1000);
  EXPECT_LE(rho, 1000 * (1 + 1e-6));
}

namespace
{
/// Adaptive RKC from y0 to t = 2; returns the max-norm error and fills the statistics.
double adaptive_error(const LinearSystem& sys, const std::vector<double>& y0, double tol,
                      std::map<std::string, double>& st)
{
  RkcOptions o;
  o.tolerance = tol;
  Rkc rkc(o);
  VelocityFunction f = [&](std::span<const double> x, std::span<double> v) { sys(x, v); };
  std::vector<double> y = y0, v(y.size()), yn(y.size()), vn(y.size());
  double t = 0, h = 1e-2;
  int steps = 0;
  f(y, v);
  while (t < 2 * (1 - 1e-12))
  {
    auto r = rkc.step(std::min(h, 2 - t), y, v, yn, vn, f);
    EXPECT_TRUE(r.end_velocity);
    y.swap(yn), v.swap(vn);
    t += r.h, h = r.h_next, ++steps;
    if (steps > 100000)
      break;
  }
  auto ex = sys.exact(y0, 2.0);
  double e = 0;
  for (std::size_t k = 0; k < y.size(); ++k)
    e = std::max(e, std::abs(y[k] - ex[k]));
  st = rkc.statistics();
  return e;
}
} // namespace

TEST(Rkc, AdaptiveStepsMeetTheToleranceOnAStiffSystem)
{
  // Stiff decays up to 1e4 (Euler is stable only for h < 2e-4: 10^4 evaluations to
  // t = 2) and a rotation of rate 1. Started near the slow manifold (stiff parts 1e-8,
  // as a capsule at rest carries only round-off in its mesh-scale modes), RKC takes
  // steps set by the rotation with many stages; the error at t = 2 stays below
  // tolerance * t (the tolerance is per unit time).
  LinearSystem sys{{1e4, 3e3, 1e3, 10}};
  std::map<std::string, double> st;
  for (double tol : {1e-3, 1e-5})
  {
    const double e = adaptive_error(sys, {1, 0, 0, 1e-8, 1e-8, 1e-8, 0.1}, tol, st);
    EXPECT_LT(e, tol * 2) << "tol " << tol;
    // Euler: 10^4 evaluations for stability alone (and a position error ~ h t / 2 = 2e-4).
    EXPECT_LT(st.at("rkc_evaluations"), tol > 1e-4 ? 2500 : 5000) << "tol " << tol;
    EXPECT_GE(st.at("rkc_stages_max"), 10) << "tol " << tol;
  }
  // A stiff transient (stiff parts 0.1 at t = 0) is resolved by smaller steps: still
  // accurate, still cheaper than Euler's stability limit alone.
  const double e = adaptive_error(sys, {1, 0, 0, 0.1, 0.1, 0.1, 0.1}, 1e-3, st);
  EXPECT_LT(e, 1e-3 * 2);
  EXPECT_LT(st.at("rkc_evaluations"), 1e4);
}

TEST(Rkc, RejectsAndRecoversFromAFailedEvaluation)
{
  // f throws EvaluationFailure when the step is too large: the step is retried smaller.
  LinearSystem sys{{100.0}};
  int calls = 0;
  VelocityFunction f = [&](std::span<const double> x, std::span<double> v)
  {
    ++calls;
    if (std::abs(x[3] - 1) > 0.5)
      throw EvaluationFailure("too far");
    sys(x, v);
  };
  std::vector<double> y{1, 0, 0, 1}, v(4), yn(4), vn(4);
  sys(y, v);
  RkcOptions o;
  o.tolerance = 1e-1;
  Rkc rkc(o);
  auto r = rkc.step(0.2, y, v, yn, vn, f);
  EXPECT_LT(r.h, 0.2);
  EXPECT_GE(rkc.statistics().at("rkc_failed_evaluations"), 1);
}

// ---------------------------------------------------------------------------------------
// GMRES and the Rosenbrock-W scheme ROS2 (issue 37).

namespace
{
/// A dense linear map as a LinearOperator.
capsule::numerics::LinearOperator dense(const std::vector<double>& A, std::size_t n)
{
  return [&A, n](std::span<const double> x, std::span<double> y)
  {
    for (std::size_t i = 0; i < n; ++i)
    {
      double s = 0;
      for (std::size_t j = 0; j < n; ++j)
        s += A[i * n + j] * x[j];
      y[i] = s;
    }
  };
}
} // namespace

TEST(Gmres, SolvesANonsymmetricSystemWithRestartsAndAPreconditioner)
{
  // A = D + N: a diagonal from 1 to 1000 and a non-symmetric coupling; the solution is
  // known (b = A x*). Restarted at 10 < n, with and without the Jacobi preconditioner.
  const std::size_t n = 60;
  std::vector<double> A(n * n, 0.0), xs(n), b(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    A[i * n + i] = 1 + 999.0 * double(i) / double(n - 1);
    if (i + 1 < n)
      A[i * n + i + 1] = 0.7, A[(i + 1) * n + i] = -0.4;
    xs[i] = std::sin(1.0 + double(i));
  }
  dense(A, n)(xs, b);
  auto jacobi = [&](std::span<const double> r, std::span<double> z)
  {
    for (std::size_t i = 0; i < n; ++i)
      z[i] = r[i] / A[i * n + i];
  };
  for (bool pre : {false, true})
  {
    std::vector<double> x(n, 0.0);
    capsule::numerics::GmresOptions o;
    o.rtol = 1e-12, o.restart = 10, o.max_iterations = 2000;
    auto r = capsule::numerics::gmres(dense(A, n), pre ? capsule::numerics::LinearOperator(jacobi)
                                                       : capsule::numerics::LinearOperator{},
                                      b, x, o);
    EXPECT_TRUE(r.converged) << pre;
    double e = 0;
    for (std::size_t i = 0; i < n; ++i)
      e = std::max(e, std::abs(x[i] - xs[i]));
    EXPECT_LT(e, 1e-7) << "preconditioned " << pre;
    if (pre)
      EXPECT_LT(r.iterations, 30);
    else
      EXPECT_GT(r.iterations, 30); // the spread spectrum needs the restarts
  }
}

namespace
{
/// y' = -L (y - g(s)), s' = 1 per block of three (y, s, z): a stiff relaxation onto
/// g(s) = cos s with rate L, plus z' = -z^2 (nonlinear, z = 1/(1 + t)). Exact solution
/// known; exact Jacobian known.
struct StiffTrack
{
  double L;
  void f(std::span<const double> x, std::span<double> v) const
  {
    v[0] = -L * (x[0] - std::cos(x[1]));
    v[1] = 1;
    v[2] = -x[2] * x[2];
  }
  std::array<double, 3> exact(double t) const
  {
    // y(0) = 1 = cos 0: y = cos t + c1 (sin t - L ...): solve y' + L y = L cos t.
    const double a = L * L / (1 + L * L), b = L / (1 + L * L);
    const double y = a * std::cos(t) + b * std::sin(t) + (1 - a) * std::exp(-L * t);
    return {y, t, 1 / (1 + t)};
  }
};

/// The exact Jacobian of StiffTrack at the linearized state, times @p scale (1: exact;
/// other values: a W-method's approximate J).
struct TrackLinearization : Linearization
{
  const StiffTrack& sys;
  double scale = 1;
  std::array<double, 3> x{};
  TrackLinearization(const StiffTrack& s, double sc) : sys(s), scale(sc) {}
  void linearize(std::span<const double> xs, std::span<const double>) override
  {
    std::copy(xs.begin(), xs.end(), x.begin());
  }
  void apply(std::span<const double> w, std::span<double> Jw) override
  {
    Jw[0] = scale * (-sys.L * w[0] - sys.L * std::sin(x[1]) * w[1]);
    Jw[1] = 0;
    Jw[2] = scale * (-2 * x[2] * w[2]);
  }
};

double ros2_error(const StiffTrack& sys, double scale, double h, double t_end,
                  std::map<std::string, double>* st = nullptr, double tol = 0,
                  const RosenbrockTableau& tab = RosenbrockTableau::ros2())
{
  RosenbrockOptions o;
  if (tol > 0)
    o.tolerance = tol, o.first_step = h;
  else
    o.fixed_step = h, o.krylov_rtol = 1e-14;
  RosenbrockW ros(o, tab);
  TrackLinearization lin(sys, scale);
  ros.set_linearization(&lin);
  VelocityFunction f = [&](std::span<const double> x, std::span<double> v) { sys.f(x, v); };
  std::vector<double> y{1, 0, 1}, v(3), yn(3), vn(3);
  double t = 0, hh = h;
  for (int i = 0; t < t_end * (1 - 1e-12) && i < 100000; ++i)
  {
    f(y, v);
    auto r = ros.step(std::min(hh, t_end - t), y, v, yn, vn, f);
    y.swap(yn);
    t += r.h, hh = r.h_next;
  }
  const auto ex = sys.exact(t_end);
  if (st)
    *st = ros.statistics();
  return std::max(std::abs(y[0] - ex[0]), std::abs(y[2] - ex[2]));
}
} // namespace

TEST(RosenbrockW, SecondOrderWithTheExactAndWithAnApproximateJacobian)
{
  // A W-method keeps its order with any J (Verwer et al. 1999): errors at t = 1 for h and
  // h/2 on a mildly stiff problem (L = 5) with J exact, J/2 and J = 0 (then ROS2 is an
  // explicit two-stage Runge-Kutta method).
  StiffTrack sys{5.0};
  for (double scale : {1.0, 0.5, 0.0})
  {
    const double e1 = ros2_error(sys, scale, 0.01, 1.0), e2 = ros2_error(sys, scale, 0.005, 1.0);
    EXPECT_NEAR(std::log2(e1 / e2), 2.0, 0.15) << "J scaled by " << scale << ": " << e1 << ", " << e2;
  }
}

TEST(RosenbrockW, LStableOnAStiffRelaxation)
{
  // L = 1e6 and h = 0.1 (h L = 1e5): an explicit method needs h < 2e-6; ROS2 with the
  // exact J is stable and, L-stable, damps the stiff mode in one step: the solution
  // follows the slow manifold y ~ cos t to O(1/L + h^2).
  StiffTrack sys{1e6};
  EXPECT_LT(ros2_error(sys, 1.0, 0.1, 2.0), 5e-3);
  // Stiff decay alone: y' = -L y, one step of h L = 1e5 leaves |R| ~ 1/(h L) or less.
  RosenbrockOptions o;
  o.fixed_step = 1.0;
  o.krylov_rtol = 1e-13;
  RosenbrockW ros(o);
  struct Decay : Linearization
  {
    void linearize(std::span<const double>, std::span<const double>) override {}
    void apply(std::span<const double> w, std::span<double> Jw) override
    {
      for (std::size_t k = 0; k < w.size(); ++k)
        Jw[k] = -1e5 * w[k];
    }
  } lin;
  ros.set_linearization(&lin);
  VelocityFunction f = [&](std::span<const double> x, std::span<double> v)
  {
    for (std::size_t k = 0; k < x.size(); ++k)
      v[k] = -1e5 * x[k];
  };
  std::vector<double> y{1, 1, 1}, v(3), yn(3), vn(3);
  f(y, v);
  ros.step(1.0, y, v, yn, vn, f);
  EXPECT_LT(std::abs(yn[0]), 1e-4);
  // R(z) -> 0 as z -> -inf (L-stability): one step at z = -1e5, against the stability
  // function of ROS2, R(z) = (1 + (1 - 2 g) z + (g^2 - 2 g + 1/2) z^2) / (1 - g z)^2.
  const double g = RosenbrockW::gamma, z = -1e5;
  const double R = (1 + (1 - 2 * g) * z + (g * g - 2 * g + 0.5) * z * z) / ((1 - g * z) * (1 - g * z));
  EXPECT_NEAR(yn[0], R, 1e-9);
}

TEST(RosenbrockW, AdaptiveStepsMeetTheToleranceAtAStiffnessRkcPaysFor)
{
  // L = 1e4: RKC's stages grow as sqrt(h L); ROS2's steps follow the slow solution. The
  // error at t = 2 stays below tolerance * t; the steps are far fewer than h L = 1 allows.
  StiffTrack sys{1e4};
  for (double tol : {1e-3, 1e-5})
  {
    std::map<std::string, double> st;
    const double e = ros2_error(sys, 1.0, 1e-2, 2.0, &st, tol);
    EXPECT_LT(e, tol * 2) << "tol " << tol;
    EXPECT_LT(st.at("ros2_accepted_steps") + st.at("ros2_rejected_steps"), tol > 1e-4 ? 200 : 2000);
  }
}

TEST(RosenbrockW, Ros34pw2IsThirdOrderWithAnyJacobianAndStiffAccurate)
{
  // Rang & Angermann 2005: a W-method of order 3. Errors at t = 1 for h and h/2 (L = 5)
  // with J exact and J/2; then the stiff relaxation (L = 1e6, h = 0.1) that ROS2 follows
  // to 5e-3, and the adaptive run (per unit time, as RKC) on L = 1e4.
  StiffTrack sys{5.0};
  const auto tab = RosenbrockTableau::ros34pw2();
  EXPECT_EQ(tab.order, 3);
  // Consistency after the transformation (k = Gamma K / g): with J = 0 the stages are
  // k_i = e_i f, e_i = 1 + sum_j c_ij e_j, and both solutions advance by h f.
  std::vector<double> e(tab.stages);
  double sum_b = 0, sum_bh = 0;
  for (int i = 0; i < tab.stages; ++i)
  {
    e[i] = 1;
    for (int j = 0; j < i; ++j)
      e[i] += tab.c[i * tab.stages + j] * e[j];
    sum_b += tab.b[i] * e[i], sum_bh += tab.b_hat[i] * e[i];
  }
  EXPECT_NEAR(sum_b, 1.0, 1e-12);
  EXPECT_NEAR(sum_bh, 1.0, 1e-12);
  for (double scale : {1.0, 0.5})
  {
    const double e1 = ros2_error(sys, scale, 0.02, 1.0, nullptr, 0, tab),
                 e2 = ros2_error(sys, scale, 0.01, 1.0, nullptr, 0, tab);
    EXPECT_NEAR(std::log2(e1 / e2), 3.0, 0.25) << "J scaled by " << scale << ": " << e1 << ", " << e2;
  }
  StiffTrack stiff{1e6};
  EXPECT_LT(ros2_error(stiff, 1.0, 0.1, 2.0, nullptr, 0, tab), 5e-3);
  StiffTrack mid{1e4};
  for (double tol : {1e-3, 1e-5})
  {
    std::map<std::string, double> st;
    const double e = ros2_error(mid, 1.0, 1e-2, 2.0, &st, tol, tab);
    EXPECT_LT(e, tol * 2) << "tol " << tol;
    EXPECT_LT(st.at("ros34pw2_accepted_steps") + st.at("ros34pw2_rejected_steps"), tol > 1e-4 ? 200 : 2000);
  }
}
