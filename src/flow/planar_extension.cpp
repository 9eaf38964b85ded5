#include "flow/planar_extension.h"

#include <cmath>
#include <fmt/format.h>

namespace capsule::flow
{

PlanarExtension::PlanarExtension(double eps_dot) : _eps_dot(eps_dot) {}

void PlanarExtension::add_velocity(std::span<const double> x, std::span<double> v) const
{
  for (std::size_t i = 0; i < x.size() / 3; ++i)
  {
    v[3 * i] += _eps_dot * x[3 * i];
    v[3 * i + 1] -= _eps_dot * x[3 * i + 1];
  }
}

double PlanarExtension::max_speed(std::span<const double> x) const
{
  double m = 0;
  for (std::size_t i = 0; i < x.size() / 3; ++i)
    m = std::max(m, std::hypot(x[3 * i], x[3 * i + 1]));
  return _eps_dot * m;
}

std::array<double, 9> PlanarExtension::gradient() const
{
  return {_eps_dot, 0, 0, 0, -_eps_dot, 0, 0, 0, 0};
}

std::string PlanarExtension::description() const
{
  return fmt::format("planar extension u = eps_dot (x, -y, 0), eps_dot = {}", _eps_dot);
}

} // namespace capsule::flow
