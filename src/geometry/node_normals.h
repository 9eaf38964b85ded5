// Node normals of a triangulated surface.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace capsule::geometry
{

/// A node on a symmetry plane x_axis = const: its normal lies in the plane.
struct PlaneNode
{
  std::int32_t node; ///< node index
  int axis;          ///< 0, 1, 2: the plane's normal direction, whose component is zeroed
};

/// Unit area-weighted node normals (3 per node) of the surface with node positions @p x
/// (3 per node) and outward triangles @p tri; the nodes of @p in_plane (the symmetry
/// planes of a static shell problem) have the plane-normal component zeroed before
/// normalizing. The one node-normal routine of the code (run, static shell, output).
std::vector<double> node_normals(std::span<const double> x, std::span<const std::int32_t> tri,
                                 std::span<const PlaneNode> in_plane = {});

} // namespace capsule::geometry
