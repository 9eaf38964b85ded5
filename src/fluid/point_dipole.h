// A surface's load as a point force dipole, far from it: its first moment, and the
// velocity that dipole induces in unbounded fluid (the far field of a force-free capsule:
// its stresslet and torque), against which the interaction of capsules far apart is
// checked (issue 38). Free of DOLFINx.
#pragma once

#include "numerics/vec3.h"

#include <array>
#include <cstdint>
#include <span>

namespace capsule::fluid
{

/// The first moment D_jk = int (y - c)_k q_j(y) dS(y) of the load @p q (3 per node, linear
/// on each flat P1 triangle: the integral is exact) about @p c, row-major (D[3 j + k]):
/// its symmetric part is the stresslet a force-free surface exerts on the fluid, its
/// antisymmetric part the torque.
std::array<double, 9> load_first_moment(std::span<const double> x,
                                        std::span<const std::int32_t> tri,
                                        std::span<const double> q, const numerics::Vec3& c);

/// The velocity at @p x of the point force dipole D (load_first_moment) at @p c in
/// unbounded fluid of viscosity @p mu, with Eq. 14's sign (v = -1/(8 pi mu) int G q):
/// u_i = -1/(8 pi mu) sum_jk D_jk dG_ij(x - y)/dy_k at y = c, G = I/r + r r/r^3.
numerics::Vec3 point_dipole_velocity(const std::array<double, 9>& D, const numerics::Vec3& c,
                                     const numerics::Vec3& x, double mu);

} // namespace capsule::fluid
