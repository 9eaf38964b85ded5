// Stokeslet boundary integral (Eq. 14 of Dupont et al. 2015) on flat P1 triangles.
// Free of DOLFINx: node positions, triangles and nodal loads in, velocities out.
#pragma once

#include <cstdint>
#include <span>

namespace capsule::fluid
{

/// Quadrature settings of the single-layer integral.
struct StokesletOptions
{
  /// An element is "far" from a target when the distance from the target to the
  /// element centroid exceeds near_factor times the element diameter; far elements
  /// use Dunavant's 7-point rule, near ones are split recursively until each piece
  /// is far (at most max_levels times).
  double near_factor = 2.0;
  int max_levels = 6;
  /// Gauss-Legendre points along the edge opposite the target for the elements that
  /// touch the target (Duffy coordinates centred on it make the integrand smooth).
  int singular_points = 8;
};

/// Disturbance velocity at every node,
///   v_i = -1/(8 pi mu) sum_e int_e (I/|r| + r r/|r|^3) . q(y) dS(y),  r = x_i - y,
/// with q interpolated linearly on each flat triangle from the nodal loads @p q.
/// @p x (3 per node), @p tri (3 per triangle), @p q (3 per node), @p v (3 per node,
/// overwritten). Threads (OpenMP) over targets. The undisturbed flow is not added.
void stokeslet_velocity(std::span<const double> x, std::span<const std::int32_t> tri,
                        std::span<const double> q, double mu, std::span<double> v,
                        const StokesletOptions& opt = {});

/// The same integral by a plain double loop over (target, element), applying the
/// rules of @p opt element by element: the obviously correct oracle for tests.
void stokeslet_velocity_reference(std::span<const double> x,
                                  std::span<const std::int32_t> tri,
                                  std::span<const double> q, double mu,
                                  std::span<double> v, const StokesletOptions& opt = {});

} // namespace capsule::fluid
