// A short-range repulsion between capsules, and between a capsule and the plane wall
// (issue 38): Stokes flow keeps surfaces apart by lubrication alone, which a mesh resolves
// only down to gaps of about one element (docs/two_surfaces.md), so below a range d0 a
// repulsive traction is added to the wall's load. No DOLFINx types.
#pragma once

#include "fluid/plane_wall.h"

#include <cstdint>
#include <span>
#include <vector>

namespace capsule::driver
{

/// The repulsion: between nodes of different surfaces closer than @c range, the pair
/// force F = strength (1 - d/range)^2 A_i A_j / range^2 along their separation (A the
/// nodes' lumped areas: equal and opposite, so the pair exerts no net force and the
/// traction is a smooth function of the gap); between a node and the plane wall closer
/// than @c range, the traction strength (1 - h/range)^2 along the wall's normal.
struct ContactLoad
{
  double range = 0;    ///< d0 (length units of the positions)
  double strength = 0; ///< kappa: the traction (force per area) at zero gap
  /// The triangles of each closed surface (flat P1), as CapsuleVelocity::surfaces.
  std::vector<std::span<const std::int32_t>> surfaces;
  const fluid::PlaneWall* wall = nullptr; ///< the plane wall, or none

  /// Add the repulsion at positions @p x to Eq. 14's load @p q (3 per node; q is minus
  /// the traction the wall exerts on the fluid, so a push along e adds -e). Returns the
  /// number of node pairs (node-wall pairs included) within range.
  std::size_t add(std::span<const double> x, std::span<double> q) const;
};

} // namespace capsule::driver
