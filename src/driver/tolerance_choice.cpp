#include "driver/tolerance_choice.h"

#include "fluid/far_field_choice.h"

#include <fmt/format.h>

namespace capsule::driver
{

ToleranceChoice default_time_tolerance(std::size_t triangles, int order)
{
  ToleranceChoice c;
  c.space_error = fluid::single_layer_discretization_error(triangles, order);
  // The largest relative time error of D12 per unit tolerance measured over the scenes
  // of docs/time_tolerance.md: P1 0.30 (the neo-Hookean membrane and the shell, first
  // order in the tolerance), P2 0.12 (the neo-Hookean membrane on icosphere:320).
  const double ratio = order == 2 ? 0.12 : 0.30;
  const double bound = c.space_error / (3 * ratio);
  c.tolerance = 1e-6;
  for (double t : {1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6})
    if (t <= bound)
    {
      c.tolerance = t;
      break;
    }
  c.source = fmt::format("default: the largest of 1e-2, 3e-3, ..., 1e-6 whose time error "
                         "({:.2g} x tolerance at most, measured) is below a third of the "
                         "mesh's estimated discretization error {:.2g}",
                         ratio, c.space_error);
  return c;
}

} // namespace capsule::driver
