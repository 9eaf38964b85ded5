#include "driver/tolerance_choice.h"

#include "fluid/far_field_choice.h"

#include <fmt/format.h>

namespace capsule::driver
{

ToleranceChoice default_time_tolerance(std::size_t triangles, int order)
{
  ToleranceChoice c;
  c.space_error = fluid::single_layer_discretization_error(triangles, order);
  c.tolerance = 1e-6;
  for (double t : {1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6})
    if (t <= c.space_error)
    {
      c.tolerance = t;
      break;
    }
  c.source = fmt::format("default: the largest of 1e-2, 3e-3, ..., 1e-6 at most the mesh's "
                         "estimated discretization error {:.2g}",
                         c.space_error);
  return c;
}

} // namespace capsule::driver
