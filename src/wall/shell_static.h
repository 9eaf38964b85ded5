// Static solve of the Reissner-Mindlin shell of forms/shell/ (MITC3 or untied) on an open
// or closed surface, with constraints and loads on node groups. No DOLFINx types here.
#pragma once

#include "mesh/surface_mesh.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace capsule::wall
{

/// Transverse-shear treatment.
enum class ShellTying
{
  mitc3,  ///< covariant shear tied at edge midpoints (N1curl interpolation), Lee & Bathe 2004
  untied, ///< shear strain taken directly from the kinematics (locks when thin)
  duran_liberman ///< P2 rotations, edge-moment tying (Duran & Liberman 1992): locking free

};

/// Linear isotropic wall material (generalized Hooke, Eq. 7) and thickness.
struct ShellMaterial
{
  double E = 1, nu = 0.3, thickness = 0.01;
  double shear_factor = 5.0 / 6.0; ///< transverse shear correction factor kappa
};

/// Zero-value constraint on a set of nodes.
struct NodeConstraint
{
  std::vector<std::int32_t> nodes;
  std::array<bool, 3> fix_u{false, false, false}; ///< fix u_x, u_y, u_z
  bool fix_rotations = false;                     ///< fix both rotation parameters
  /// Symmetry plane {x[axis] = const}: u[axis] = 0 and the director stays in the plane.
  std::optional<int> symmetry_axis;
};

/// A force applied at every node of a set.
struct PointLoad
{
  std::vector<std::int32_t> nodes;
  std::array<double, 3> force{};
};

/// External loads.
struct StaticLoads
{
  std::array<double, 3> area_force{}; ///< per unit reference area, e.g. gravity
  double pressure = 0;                ///< along the triangle normals (outward if closed)
  std::vector<PointLoad> points;
};

/// Result of a static solve.
struct StaticResult
{
  std::vector<double> displacement; ///< 3 per node
  int newton_iterations = 0;
  double residual_norm = 0;         ///< after the last iteration
  std::size_t num_dofs = 0;
};

/// Solve the static shell problem on @p m. With max_newton = 1 this is the linear
/// (small-displacement) solution, one Newton step from the reference state.
StaticResult solve_shell_static(const mesh::SurfaceMesh& m, ShellTying tying,
                                const ShellMaterial& mat,
                                const std::vector<NodeConstraint>& constraints,
                                const StaticLoads& loads, int max_newton = 1,
                                double newton_rtol = 1e-10);

/// Area-weighted node normals of @p m (consistent with its triangle orientation), with
/// the component along @p symmetry_axis removed at nodes of symmetry constraints.
std::vector<double> shell_node_normals(const mesh::SurfaceMesh& m,
                                       const std::vector<NodeConstraint>& constraints);

} // namespace capsule::wall
