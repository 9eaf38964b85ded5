// Heun's method (explicit trapezoidal rule) on Eq. 15.
#pragma once

#include "time/integrator.h"

#include <vector>

namespace capsule::time
{

/// x_new = x + h/2 (f(x) + f(x + h f(x))): second order, two evaluations per step, the
/// same real stability interval as Euler (h rho < 2).
class Heun : public Integrator
{
public:
  std::string name() const override { return "heun"; }
  int order() const override { return 2; }
  double stability_interval() const override { return 2.0; }
  StepResult step(double h, std::span<const double> x, std::span<const double> v0,
                  std::span<double> x_new, std::span<double> v_end,
                  const VelocityFunction& f) override;
  std::map<std::string, double> statistics() const override;

private:
  std::vector<double> _v2;
};

} // namespace capsule::time
