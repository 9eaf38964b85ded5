// The discrete volume flux of a node velocity field on a closed surface, and its removal.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace capsule::geometry
{

/// The gradient N of the enclosed volume with respect to the node positions @p x (3 per
/// node) of the closed surface of @p triangles (@p order 1: three nodes each, flat; 2:
/// six-node curved triangles, gmsh order): N_i = dV/dx_i, so that the volume flux of node
/// velocities u (with the element's interpolation) is F = sum_i N_i . u_i exactly. Flat
/// triangles: a third of the area vectors of the triangles at node i. Curved: the
/// integral of the shape function phi_i times n dS over the triangles at node i (exact
/// by collapsed_gauss(5): degree 4), the gradient of the volume inertia_ellipsoid
/// measures; a vertex's phi_i integrates to about 0, so the flat rule's A/12 per
/// triangle there would hold another volume than the one measured (issue 36).
std::vector<double> volume_gradient(std::span<const double> x,
                                    std::span<const std::int32_t> triangles, int order);

/// Remove the volume flux F = sum_i N_i . u_i (N = volume_gradient) from the node
/// velocities @p u: u -= F N / |N|^2 (a rank-one correction). Used where the exact
/// velocity has no flux (an incompressible inner liquid) and the discretization leaves
/// one: the viscosity-contrast solve, a prestressed capsule, fluid.keep_volume. For
/// order 1 the arithmetic of the flat rule, bit for bit as before.
void remove_volume_flux(std::span<const double> x, std::span<const std::int32_t> triangles,
                        int order, std::span<double> u);

} // namespace capsule::geometry
