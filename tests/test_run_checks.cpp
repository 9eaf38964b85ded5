// The periodic stop (driver/run_checks.h test_periodic) on synthetic histories with known
// answers: a sustained oscillation of Theta is periodic with its period, a damped one is
// not until it no longer changes, a steady Theta is not, and a tumbling capsule's folded
// inclination (Jeffery 1922, Proc. R. Soc. A 102) repeats every half turn.
#include "driver/run_checks.h"
#include "io/scene.h"

#include <cmath>
#include <deque>
#include <gtest/gtest.h>

using namespace capsule;

namespace
{
std::deque<std::array<double, 3>> history(double t_end, double dt, double (*theta)(double))
{
  std::deque<std::array<double, 3>> h;
  for (double t = 0; t <= t_end + 1e-12; t += dt)
    h.push_back({t, 0.3 + 0.01 * std::sin(t), theta(t)});
  return h;
}

io::Scene periodic_scene(double tol, double window)
{
  io::Scene sc;
  sc.until_steady = true;
  sc.steady_tolerance = 1e-3;
  sc.periodic_tolerance = tol;
  sc.periodic_window = window;
  return sc;
}
} // namespace

TEST(PeriodicStop, SustainedOscillationIsPeriodicWithItsPeriod)
{
  const auto h = history(40, 0.03, [](double t) { return 0.2 + 0.05 * std::sin(2 * M_PI * t / 7); });
  const auto p = driver::test_periodic(h, 40, periodic_scene(0.02, 20));
  EXPECT_TRUE(p.periodic);
  EXPECT_FALSE(p.tumbling);
  EXPECT_GE(p.theta.cycles, 2);
  EXPECT_NEAR(p.theta.period, 7, 0.01 * 7);
  EXPECT_NEAR(p.theta.amplitude, 0.05, 0.002);
  EXPECT_NEAR(p.theta.mean, 0.2, 0.002);
}

TEST(PeriodicStop, DampedOscillationIsNotPeriodic)
{
  // amplitude e^{-t/10}: successive cycles differ by 50 %, far beyond 2 %
  const auto h = history(40, 0.03, [](double t)
                         { return 0.2 + 0.05 * std::exp(-t / 10) * std::sin(2 * M_PI * t / 7); });
  EXPECT_FALSE(driver::test_periodic(h, 40, periodic_scene(0.02, 20)).periodic);
}

TEST(PeriodicStop, SteadyThetaIsNotPeriodicAndNoStopWithoutTheKey)
{
  const auto h = history(40, 0.03, [](double) { return 0.2; });
  EXPECT_FALSE(driver::test_periodic(h, 40, periodic_scene(0.02, 20)).periodic);
  const auto osc = history(40, 0.03, [](double t) { return 0.2 + 0.05 * std::sin(t); });
  io::Scene off = periodic_scene(0.02, 20);
  off.periodic_tolerance.reset();
  EXPECT_FALSE(driver::test_periodic(osc, 40, off).periodic);
  // before one window has passed, never
  EXPECT_FALSE(driver::test_periodic(osc, 15, periodic_scene(0.02, 20)).periodic);
}

TEST(PeriodicStop, TumblingRepeatsEveryHalfTurn)
{
  // Jeffery's orbit, r = 2, folded into (-pi/2, pi/2] as history.csv holds it: period
  // 2 pi (r + 1/r) = 15.71; the folded inclination repeats every half of it.
  const auto h = history(40, 0.02, [](double t) { return std::atan(2 * std::tan(-t / 2.5)); });
  const auto p = driver::test_periodic(h, 40, periodic_scene(0.02, 20));
  EXPECT_TRUE(p.periodic);
  EXPECT_TRUE(p.tumbling);
  EXPECT_NEAR(2 * p.theta.period, 2 * M_PI * 2.5, 0.01 * 2 * M_PI * 2.5);
}

// The steady stop (issue 36, item 4): a window holding a few samples proved nothing (a
// run with stop.steady_window = 0.01 stopped "steady" after one step at D12 = 0.010, the
// settled value ~0.40). A constant D12 and Theta is steady once the window holds
// min_steady_samples states, not before; a D12 still rising by 1 % over the window is not.
TEST(SteadyStop, NeedsEnoughSamplesInTheWindow)
{
  io::Scene sc;
  sc.until_steady = true;
  sc.steady_tolerance = 1e-3;
  sc.steady_window = 1;
  geometry::ShapeMeasures shape;
  shape.D12 = 0.4, shape.theta = 0.1 * M_PI;
  // steps of 0.5: the window [t - 1, t] holds 3 states
  std::deque<std::array<double, 3>> coarse;
  bool steady = false;
  for (double t = 0; t <= 4 + 1e-12; t += 0.5)
    steady = driver::record_and_test_steady(coarse, t, shape, sc);
  EXPECT_FALSE(steady);
  // steps of 0.2: 6 states, steady
  std::deque<std::array<double, 3>> fine;
  for (double t = 0; t <= 4 + 1e-12; t += 0.2)
    steady = driver::record_and_test_steady(fine, t, shape, sc);
  EXPECT_TRUE(steady);
  // rising by 1 % of D12 per unit time: not steady at tolerance 1e-3
  std::deque<std::array<double, 3>> rising;
  for (double t = 0; t <= 4 + 1e-12; t += 0.2)
  {
    shape.D12 = 0.4 * (1 + 0.01 * t);
    steady = driver::record_and_test_steady(rising, t, shape, sc);
  }
  EXPECT_FALSE(steady);
}
