// The one time loop: a capsule in simple shear flow (Eq. 1, 14, 15).
#pragma once

#include "io/scene.h"

#include <iosfwd>
#include <string>

namespace capsule::driver
{

/// Constant C of the explicit-Euler stability bound gamma_dot dt < C dx Ca_s / ell
/// (Eq. 19; dx = Table I mesh size). See docs/stability.md for how it was measured.
inline constexpr double eq19_constant = 0.3;
/// Fraction of the Eq. 19 bound used when the scene gives no time.dt.
inline constexpr double eq19_safety = 0.5;

/// Default time step: eq19_safety * eq19_constant * dx * Ca_s / ell, in 1/gamma_dot.
double default_time_step(double dx, double ell, double Ca_s);

/// Exit codes of `capsule run`.
enum ExitCode : int
{
  ok = 0,
  bad_input = 1,
  unstable = 3,
};

/// Run @p scene, writing history.csv, summary.json and fields.xdmf/.h5 into @p out_dir
/// (created). Everything the run needs is validated before the directory is created.
/// Prints the result to @p log. Returns ExitCode::unstable (keeping the last good
/// output) if the run blows up. Throws on bad input (mesh, law, parameters).
int run_shear(const io::Scene& scene, const std::string& out_dir, std::ostream& log,
              bool progress = true);

} // namespace capsule::driver
