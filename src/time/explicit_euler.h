// Explicit Euler on Eq. 15 (the paper's scheme).
#pragma once

#include "time/integrator.h"

namespace capsule::time
{

/// x_new = x + h f(x): first order, stable for h rho < 2 on the negative real axis.
class ExplicitEuler : public Integrator
{
public:
  std::string name() const override { return "euler"; }
  int order() const override { return 1; }
  double stability_interval() const override { return 2.0; }
  StepResult step(double h, std::span<const double> x, std::span<const double> v0,
                  std::span<double> x_new, std::span<double> v_end,
                  const VelocityFunction& f) override;
  std::map<std::string, double> statistics() const override;

private:
  long _steps = 0;
};

} // namespace capsule::time
