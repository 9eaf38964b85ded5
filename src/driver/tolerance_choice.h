// The default time.tolerance of an error-controlled scheme (rkc), chosen from the mesh.
#pragma once

#include <cstddef>
#include <string>

namespace capsule::driver
{

/// time.tolerance and where it came from.
struct ToleranceChoice
{
  double tolerance = 0;         ///< allowed position error per unit time (in ell)
  double space_error = 0;       ///< the mesh's estimated discretization error (default only)
  std::string source = "scene"; ///< "scene" or the rule that chose it
};

/// The tolerance of a run whose scene leaves time.tolerance unset: the largest of 1e-2,
/// 3e-3, 1e-3, 3e-4, ..., 1e-6 whose time error stays below a third of the mesh's
/// estimated relative discretization error E (fluid::single_layer_discretization_error
/// of @p triangles elements of order @p order: P1 6.4e-3 at icosphere:1280, 1.6e-3 at
/// 5120; P2 1.5e-4 at 320), with the time error taken as r x tolerance, r the largest
/// ratio measured in docs/time_tolerance.md (demos/time_tolerance/run): P1 0.30, P2 0.12.
/// P1 icosphere:1280 3e-3, 5120 1e-3; P2 icosphere:320 3e-4, 1280 1e-5.
ToleranceChoice default_time_tolerance(std::size_t triangles, int order);

} // namespace capsule::driver
