#include "time/heun.h"

namespace capsule::time
{

StepResult Heun::step(double h, std::span<const double> x, std::span<const double> v0,
                      std::span<double> x_new, std::span<double>, const VelocityFunction& f)
{
  _v2.resize(x.size());
  for (std::size_t k = 0; k < x.size(); ++k)
    x_new[k] = x[k] + h * v0[k]; // Euler predictor
  f(x_new, _v2);
  for (std::size_t k = 0; k < x.size(); ++k)
    x_new[k] = x[k] + 0.5 * h * (v0[k] + _v2[k]);
  return {h, h, false};
}

std::map<std::string, double> Heun::statistics() const
{
  return {{"evaluations_per_step", 2.0}};
}

} // namespace capsule::time
