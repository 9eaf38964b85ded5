// The time integrators a scene can name (time.scheme): one registry entry per scheme.
#pragma once

#include "time/integrator.h"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace capsule::time
{

/// What an integrator is built from: the scene's [time] settings that schemes read.
struct IntegratorInput
{
  double tolerance = 1e-4;   ///< time.tolerance (error-controlled schemes)
  std::optional<double> dt;  ///< time.dt: a fixed step
  int spectral_refresh = 25; ///< time.spectral_refresh (stabilized schemes)
  int max_stages = 200;      ///< time.max_stages
  int stages = 0;            ///< time.stages: a fixed stage count (0: from rho)
  double length_scale = 1;   ///< capsule.radius: the length of the error norm
};

/// One time scheme, as the scene's time.scheme names it.
struct IntegratorKind
{
  std::string name;  ///< time.scheme
  std::string title; ///< as the summary names it ("Explicit Euler")
  std::string help;  ///< for --help
  /// Velocity evaluations per step (for the cost estimate; RKC: a typical value).
  double evaluations_per_step = 1;
  /// Chooses its step by error control from time.tolerance unless time.dt is given.
  bool error_controlled = false;
  /// Chooses its stage count from the spectral radius rho (the Eq. 19 default dt and
  /// its stiff-wall scaling do not apply).
  bool stabilized = false;
  /// Build it.
  std::function<std::unique_ptr<Integrator>(const IntegratorInput&)> make;
  /// Solves with the velocity's linearization (the wall's tangent and the fluid's
  /// operator): needs set_linearization() before its first step.
  bool linearly_implicit = false;
};

/// Every scheme, in the order --help lists them. Adding an integrator is its class in
/// src/time/NAME.{h,cpp} and one entry here.
const std::vector<IntegratorKind>& integrator_kinds();

/// The scheme named @p name; throws std::invalid_argument for a name not in
/// integrator_kinds().
const IntegratorKind& integrator_kind(const std::string& name);

/// The integrator named @p name built from @p input.
std::unique_ptr<Integrator> make_integrator(const std::string& name, const IntegratorInput& input);

} // namespace capsule::time
