// The one time loop: a capsule in simple shear flow (Eq. 1, 14, 15).
#pragma once

#include "io/scene.h"

#include <iosfwd>
#include <string>

namespace capsule::driver
{

/// Explicit-Euler stability bound (Eq. 19) as measured for the membrane capsule:
///   gamma_dot dt_c = C dx Ca_s / (ell (1 + Ca_s)),  C = eq19_constant,
/// dx the Table I mesh size. The 1/(1 + Ca_s) factor is the measured stiffening at large
/// deformation (dt_c grows slower than Ca_s); see docs/stability.md and
/// demos/stability/eq19_limit.py for the measurements (C = 0.36 is below all of them).
inline constexpr double eq19_constant = 0.36;
/// Fraction of the Eq. 19 bound used when the scene gives no time.dt.
inline constexpr double eq19_safety = 0.5;

/// Measured stability bound dt_c of Eq. 19 (see eq19_constant), in 1/gamma_dot.
double stability_time_step(double dx, double ell, double Ca_s);

/// Default time step: eq19_safety * stability_time_step(...).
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
