#include "flow/simple_shear.h"

#include <cmath>
#include <fmt/format.h>

namespace capsule::flow
{

SimpleShear::SimpleShear(double gamma_dot) : _gamma_dot(gamma_dot) {}

void SimpleShear::add_velocity(std::span<const double> x, std::span<double> v) const
{
  for (std::size_t i = 0; i < x.size() / 3; ++i)
    v[3 * i] += _gamma_dot * x[3 * i + 1];
}

double SimpleShear::max_speed(std::span<const double> x) const
{
  double ymax = 0;
  for (std::size_t i = 0; i < x.size() / 3; ++i)
    ymax = std::max(ymax, std::abs(x[3 * i + 1]));
  return _gamma_dot * ymax;
}

std::array<double, 9> SimpleShear::gradient() const
{
  return {0, _gamma_dot, 0, 0, 0, 0, 0, 0, 0};
}

std::string SimpleShear::description() const
{
  return fmt::format("simple shear u = gamma_dot (y, 0, 0), gamma_dot = {}", _gamma_dot);
}

} // namespace capsule::flow
