// The time integrator of a scene's [time] table.
#pragma once

#include "io/scene.h"
#include "time/integrator.h"

#include <memory>

namespace capsule::time
{

/// The integrator of time.scheme: ExplicitEuler ("euler"), Heun ("heun") or Rkc ("rkc",
/// with time.tolerance, time.dt as a fixed step, time.spectral_refresh, time.max_stages,
/// time.stages and capsule.radius as the length scale of its error norm).
std::unique_ptr<Integrator> make_integrator(const io::Scene& scene);

} // namespace capsule::time
