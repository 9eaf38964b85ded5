#include "flow/linear_flow.h"

#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace capsule::flow
{

LinearFlow::LinearFlow(const std::array<double, 9>& L) : _L(L)
{
  double m = 0;
  for (double a : L)
  {
    if (!std::isfinite(a))
      throw std::invalid_argument("the velocity gradient has a non-finite entry");
    m = std::max(m, std::abs(a));
  }
  if (m == 0)
    throw std::invalid_argument("the velocity gradient is zero (no flow)");
  const double tr = L[0] + L[4] + L[8];
  if (std::abs(tr) > 1e-12 * m)
    throw std::invalid_argument(fmt::format(
        "the velocity gradient has trace {:.3g}; an incompressible flow needs trace 0", tr));
}

void LinearFlow::add_velocity(std::span<const double> x, std::span<double> v) const
{
  for (std::size_t i = 0; i < x.size() / 3; ++i)
    for (int r = 0; r < 3; ++r)
      v[3 * i + r] += _L[3 * r] * x[3 * i] + _L[3 * r + 1] * x[3 * i + 1]
                      + _L[3 * r + 2] * x[3 * i + 2];
}

double LinearFlow::max_speed(std::span<const double> x) const
{
  double m = 0;
  for (std::size_t i = 0; i < x.size() / 3; ++i)
  {
    double s = 0;
    for (int r = 0; r < 3; ++r)
    {
      double u = _L[3 * r] * x[3 * i] + _L[3 * r + 1] * x[3 * i + 1] + _L[3 * r + 2] * x[3 * i + 2];
      s += u * u;
    }
    m = std::max(m, std::sqrt(s));
  }
  return m;
}

std::string LinearFlow::description() const
{
  return fmt::format("linear flow u = L x, L = [[{}, {}, {}], [{}, {}, {}], [{}, {}, {}]]",
                     _L[0], _L[1], _L[2], _L[3], _L[4], _L[5], _L[6], _L[7], _L[8]);
}

} // namespace capsule::flow
