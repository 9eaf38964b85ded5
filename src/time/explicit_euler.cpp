#include "time/explicit_euler.h"

namespace capsule::time
{

StepResult ExplicitEuler::step(double h, std::span<const double> x,
                               std::span<const double> v0, std::span<double> x_new,
                               std::span<double>, const VelocityFunction&)
{
  for (std::size_t k = 0; k < x.size(); ++k)
    x_new[k] = x[k] + h * v0[k]; // Eq. 15
  ++_steps;
  return {h, h, false};
}

std::map<std::string, double> ExplicitEuler::statistics() const
{
  return {{"evaluations_per_step", 1.0}};
}

} // namespace capsule::time
