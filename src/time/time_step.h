// Default time steps: the measured Eq. 19 bound and the spectral-radius bound.
#pragma once

namespace capsule::time
{

/// Explicit-Euler stability bound (Eq. 19) as measured for the Hooke membrane capsule in
/// simple shear: rate dt_c = C dx Ca_s / (ell (1 + g Ca_s)), C = eq19_constant, dx the
/// Table I mesh size, g the flow's shear-equivalent factor (1 for simple shear, 2 for
/// planar extension). The 1/(1 + g Ca_s) factor is the measured stiffening at large
/// deformation; see docs/stability.md and demos/stability/eq19_limit.py.
inline constexpr double eq19_constant = 0.36;
/// Fraction of a stability bound used when the scene gives no time.dt.
inline constexpr double eq19_safety = 0.5;

/// Measured stability bound dt_c of Eq. 19 (see eq19_constant), in 1/rate.
double stability_time_step(double dx, double ell, double Ca_s, double g = 1.0);

/// eq19_safety * stability_time_step(...).
double default_time_step(double dx, double ell, double Ca_s, double g = 1.0);

} // namespace capsule::time
