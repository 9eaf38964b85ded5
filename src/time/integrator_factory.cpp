#include "time/integrator_factory.h"

#include "time/explicit_euler.h"
#include "time/heun.h"
#include "time/rkc.h"
#include "time/rosenbrock_w.h"

#include <stdexcept>

namespace capsule::time
{

const std::vector<IntegratorKind>& integrator_kinds()
{
  static const std::vector<IntegratorKind> kinds{
      {"euler", "Explicit Euler", "explicit Euler (Eq. 15)", 1, false, false,
       [](const IntegratorInput&) { return std::make_unique<ExplicitEuler>(); }},
      {"heun", "Heun", "2nd order, two evaluations per step", 2, false, false,
       [](const IntegratorInput&) { return std::make_unique<Heun>(); }},
      {"rkc", "RKC",
       "2nd-order Runge-Kutta-Chebyshev: s stages, stable for dt rho <= 0.65 s^2, s chosen "
       "from rho, dt from the error",
       3, true, true,
       [](const IntegratorInput& in)
       {
         RkcOptions o;
         o.tolerance = in.tolerance;
         o.fixed_step = in.dt;
         o.spectral_refresh = in.spectral_refresh;
         o.max_stages = in.max_stages;
         o.fixed_stages = in.stages;
         o.length_scale = in.length_scale;
         return std::make_unique<Rkc>(o);
       }},
      {"ros2", "ROS2",
       "2nd-order Rosenbrock-W (linearly implicit, L-stable): two evaluations and two "
       "Krylov solves over the wall's tangent per step, dt from the error",
       10, true, false,
       [](const IntegratorInput& in)
       {
         RosenbrockOptions o;
         o.tolerance = in.tolerance;
         o.fixed_step = in.dt;
         o.length_scale = in.length_scale;
         return std::make_unique<RosenbrockW>(o, RosenbrockTableau::ros2());
       },
       true},
      {"ros34pw2", "ROS34PW2",
       "3rd-order Rosenbrock-W (Rang & Angermann 2005; linearly implicit, stiffly "
       "accurate): three evaluations and four Krylov solves per step, dt from the error",
       20, true, false,
       [](const IntegratorInput& in)
       {
         RosenbrockOptions o;
         o.tolerance = in.tolerance;
         o.fixed_step = in.dt;
         o.length_scale = in.length_scale;
         return std::make_unique<RosenbrockW>(o, RosenbrockTableau::ros34pw2());
       },
       true},
  };
  return kinds;
}

const IntegratorKind& integrator_kind(const std::string& name)
{
  for (const auto& k : integrator_kinds())
    if (k.name == name)
      return k;
  throw std::invalid_argument("no time scheme named '" + name + "'");
}

std::unique_ptr<Integrator> make_integrator(const std::string& name, const IntegratorInput& input)
{
  return integrator_kind(name).make(input);
}

} // namespace capsule::time
