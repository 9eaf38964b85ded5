// A triangulated closed surface: node positions and triangles, no DOLFINx types.
#pragma once

#include "mesh/element.h"

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace capsule::mesh
{

/// Node positions (x0,y0,z0,x1,...) and triangles (three node indices each).
struct SurfaceMesh
{
  std::vector<double> x;                ///< 3 coordinates per node
  /// Node indices of each triangle: 3 (order 1, flat) or 6 (order 2, curved six-node
  /// triangles in gmsh/VTK order v0, v1, v2, m01, m12, m20).
  std::vector<std::int32_t> triangles;
  int order = 1; ///< geometric order of the triangles: 1 or 2
  std::vector<std::int64_t> node_tags;  ///< label of each node in messages (file tags)
  std::string source;                   ///< where the mesh came from (file or spec)
  /// Named node sets (gmsh physical groups of any dimension), node indices.
  std::map<std::string, std::vector<std::int32_t>> node_groups;

  /// Number of nodes.
  std::size_t num_nodes() const { return x.size() / 3; }
  /// Number of triangles.
  std::size_t num_triangles() const { return triangles.size() / nodes_per_triangle(); }
  /// Nodes per triangle: 3 or 6 (the element descriptor's).
  std::size_t nodes_per_triangle() const { return element(order).nodes_per_triangle; }
  /// Label used for node @p i in error messages.
  std::int64_t tag(std::int32_t i) const
  {
    return node_tags.empty() ? i : node_tags[i];
  }
};

/// A mesh that cannot be used, with a message naming the source and the defect.
class MeshError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// What check_surface_mesh changed to make a mesh usable.
struct MeshRepair
{
  std::size_t removed_unused_nodes = 0; ///< nodes referenced by no triangle
  std::size_t flipped_triangles = 0;    ///< triangles reoriented (consistency or outward)
};

/// Check that @p m is a closed, connected, orientable 2-manifold without degenerate
/// triangles, then orient every triangle outward (positive enclosed volume).
/// Unused nodes are removed (node_groups follow). Throws MeshError naming m.source and
/// the first defect, e.g. "boundary edge between nodes 17 and 42".
/// With @p closed = false (open shells) boundary edges are allowed and the triangles
/// are only made consistent with the first one. Six-node triangles (order 2): the flat
/// mesh of their vertices is checked so, each edge must have one mid-edge node shared
/// by its two triangles, no node may be unused, and no curved triangle may fold.
MeshRepair check_surface_mesh(SurfaceMesh& m, bool closed = true);

/// Mesh size of Table I of the paper: the edge of the equilateral triangle whose area
/// is the mean triangle area, sqrt(4 A / (sqrt(3) N_E)). (For six-node triangles, of
/// their flat vertex triangles, like the three functions below: the distance between
/// nodes is half of it.)
double table1_mesh_size(const SurfaceMesh& m);

/// Mean edge length.
double mean_edge_length(const SurfaceMesh& m);

/// Total area of the flat triangles.
double surface_area(const SurfaceMesh& m);

/// Volume enclosed by the (outward oriented) triangles.
double enclosed_volume(const SurfaceMesh& m);

/// The surfaces @p parts as one mesh of several closed components (the fluid's list of
/// surfaces, issue 38): nodes and triangles in the order of the parts, each part's node
/// indices shifted by the nodes before it; node tags and groups are not kept. Throws
/// MeshError if the parts' element orders differ or there are none.
SurfaceMesh disjoint_union(const std::vector<SurfaceMesh>& parts);

} // namespace capsule::mesh
