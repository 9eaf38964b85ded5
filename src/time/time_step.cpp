#include "time/time_step.h"

namespace capsule::time
{

double stability_time_step(double dx, double ell, double Ca_s, double g)
{
  return eq19_constant * dx * Ca_s / (ell * (1 + g * Ca_s));
}

double default_time_step(double dx, double ell, double Ca_s, double g)
{
  return eq19_safety * stability_time_step(dx, ell, Ca_s, g);
}

} // namespace capsule::time
