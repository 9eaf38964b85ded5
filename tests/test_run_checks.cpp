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
