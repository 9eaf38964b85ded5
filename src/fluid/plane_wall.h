// A no-slip plane wall by Blake's (1971) image system: the Green's function of Stokes flow
// bounded by a plane is the Stokeslet G(x - y) plus an image part W(x, y) (a Stokeslet, a
// Stokeslet doublet and a source dipole at the mirror point of y), exact for a plane, so the
// wall needs no mesh (issue 38). Free of DOLFINx: node positions, triangles and nodal loads
// in, velocities out.
#pragma once

#include "fluid/point_dipole.h"
#include "fluid/stokeslet.h"
#include "numerics/vec3.h"

#include <array>
#include <cstdint>
#include <span>

namespace capsule::fluid
{

/// The no-slip plane {x[normal_axis] = position}; the fluid fills x[normal_axis] > position.
struct PlaneWall
{
  int normal_axis = 1;   ///< 0, 1 or 2 (1: the plane y = position, as in u = rate y)
  double position = 0.0;
};

/// The image part W(x, y) of Blake's Green's function, row-major (W[3 i + j]: velocity
/// component i of a force along j), in the normalization of G = I/r + r r/r^3: the
/// velocity of a point force f at y is (G(x - y) + W(x, y)) f / (8 pi mu), which vanishes
/// for x on the wall. Blake, J. R. 1971 Proc. Camb. Phil. Soc. 70, 303-310, Eq. (3.3):
///   W_ij = -S_ij(R) + 2 h s_j d/dR_j [h R_i/R^3 - (delta_i3/R + R_i R_3/R^3)],
/// R = x - y*, y* the mirror point of y, h the height of y over the wall, s = (1, 1, -1)
/// (axis 3 the wall normal). Throws std::invalid_argument if y is not above the wall.
std::array<double, 9> blake_image_tensor(const numerics::Vec3& x, const numerics::Vec3& y,
                                         const PlaneWall& wall);

/// How the wall's share of the single layer is integrated.
struct PlaneWallOptions
{
  /// The interior rule on every element (vertex: dunavant7, as interior_rule()).
  FarRule rule = FarRule::dunavant3;
  /// An element (or piece) wider than this times its lowest corner's height over the wall
  /// is split in four, recursively, at most max_levels times: W's singularity (the mirror
  /// of the nearest source point) is that height away from every target, so a piece of
  /// this size sees W smooth whatever the target.
  double near_wall_factor = 1.0;
  int max_levels = 6;
  /// Only the targets [target_begin, target_end) (an MPI rank's share); the other
  /// entries of v are left as they are.
  std::size_t target_begin = 0, target_end = static_cast<std::size_t>(-1);
};

/// v_i += -1/(8 pi mu) sum_e int_e W(x_i, y) . q(y) dS(y) at the target nodes i: the
/// wall's share of the single layer of Eq. 14 on flat P1 triangles (@p x 3 per node,
/// @p tri 3 per triangle, @p q 3 per node, linear on each element), by @p opt's rule on
/// every element or on its pieces near the wall. Its quadrature error falls as (piece
/// size / its height over the wall)^(degree + 1). Throws std::invalid_argument on sizes,
/// mu <= 0, bad options, or a node not above the wall.
void add_plane_wall_velocity(std::span<const double> x, std::span<const std::int32_t> tri,
                             std::span<const double> q, double mu, const PlaneWall& wall,
                             std::span<double> v, const PlaneWallOptions& opt = {});

/// The velocity at @p c that the wall's image of a point force dipole D (load_first_moment,
/// fluid/point_dipole.h)
/// at @p c induces: u_i = -1/(8 pi mu) sum_jk D_jk dW_ij(c, y)/dy_k at y = c (central
/// differences of blake_image_tensor, step 1e-4 of the height). Its normal component is
/// the far-field migration velocity of a force-free particle, decaying as height^-2.
numerics::Vec3 point_dipole_image_velocity(const std::array<double, 9>& D, const numerics::Vec3& c,
                                           double mu, const PlaneWall& wall);

/// The smallest height of a node of @p x (3 per node) over the wall (negative if a node is
/// below it).
double distance_to_wall(std::span<const double> x, const PlaneWall& wall);

} // namespace capsule::fluid
