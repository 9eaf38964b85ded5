#include "time/integrator_factory.h"

#include "time/explicit_euler.h"
#include "time/heun.h"
#include "time/rkc.h"

namespace capsule::time
{

std::unique_ptr<Integrator> make_integrator(const io::Scene& sc)
{
  if (sc.scheme == "heun")
    return std::make_unique<Heun>();
  if (sc.scheme == "rkc")
  {
    RkcOptions o;
    o.tolerance = sc.tolerance;
    o.fixed_step = sc.dt;
    o.spectral_refresh = sc.spectral_refresh;
    o.max_stages = sc.max_stages;
    o.fixed_stages = sc.stages;
    o.length_scale = sc.radius;
    return std::make_unique<Rkc>(o);
  }
  return std::make_unique<ExplicitEuler>();
}

} // namespace capsule::time
