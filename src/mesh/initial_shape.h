// The shape a run starts from, apart from the stress-free (reference) surface of the wall:
// the same triangles, other node positions (capsule.initial_shape, capsule.inflation).
#pragma once

#include "mesh/surface_mesh.h"

#include <array>
#include <string>
#include <vector>

namespace capsule::mesh
{

/// What capsule.initial_shape and capsule.inflation ask for.
struct InitialShape
{
  /// "" or "reference": the reference surface; "sphere": its nodes projected radially
  /// (from the centroid) on the sphere of its volume; "spheroid:R": the reference
  /// stretched by the volume-preserving map R^(2/3) along @p axis and R^(-1/3) across it
  /// (a sphere becomes the spheroid of aspect ratio R in [0.2, 5]); "red_cell": its nodes
  /// directions from the centroid mapped on the Evans-Fung biconcave cell of its volume,
  /// symmetry axis along @p axis (map_to_evans_fung), the identity on a red_cell:N_E
  /// mesh (already the cell); otherwise a gmsh
  /// .geo/.msh path (relative to the scene's folder) whose mesh has the reference's
  /// nodes and triangles in the same order, at other positions.
  std::string shape;
  /// For the mapped shapes ("sphere", "spheroid:R", "red_cell"): scale the shape about its
  /// centroid to the reference's area instead of its volume (capsule.initial_size =
  /// "area": a stress-free cytoskeleton of the cell's area and a larger volume).
  bool match_area = false;
  /// The shape above scaled by this factor about its centroid (>= 1: an inflation
  /// prestress, Lac & Barthes-Biesel 2005: the stress-free surface is the reference, the
  /// run starts inflated by this stretch).
  double inflation = 1;
  /// The direction of a spheroid's symmetry axis (capsule.orientation), normalized here.
  std::array<double, 3> axis{1, 0, 0};
};

/// The node positions (3 per node) a run starts from, for the stress-free surface
/// @p reference (already oriented). The default (shape "" or "reference", inflation 1)
/// returns reference.x unchanged, bit for bit. A mesh file is loaded with @p radius,
/// @p base_dir and the reference's element order, turned by @p shape.axis like the
/// reference, and must have the reference's triangles (the same node indices). A start
/// other than the reference passes check_start. Throws MeshError naming the key and
/// the defect.
std::vector<double> initial_positions(const SurfaceMesh& reference, const InitialShape& shape,
                                      double radius, const std::string& base_dir);

/// The largest principal stretch, and the smallest, of a triangle that check_start accepts
/// from the stress-free shape. The documented starts stay well within them (spheroid:5 on
/// an icosphere 2.92, spheroid:0.2 compresses to 0.342, the red cell on its spheroid of the
/// same area 1.59, inflation 1.5); a red_cell mesh started as a sphere (1.27 and 0.096)
/// runs with a Hooke wall, buckling; the red cell mapped twice reached 5.7 and 0.058
/// (issue 36: six huge flat triangles, every wall stopped at step 1).
inline constexpr double kMaxStartStretch = 5.0, kMinStartStretch = 0.05;

/// Refuses a start @p x (positions of @p reference's nodes) that cannot be right: a
/// triangle stretched beyond kMaxStartStretch or compressed below kMinStartStretch from
/// the reference (squashed or degenerate: a vanishing area), or two
/// neighbouring triangles folded onto each other. @p what names the initial shape in the
/// MeshError, with the mesh.
void check_start(const SurfaceMesh& reference, const std::vector<double>& x,
                 const std::string& what);

/// True when @p s names the reference shape itself ("" or "reference").
inline bool is_reference_shape(const std::string& s) { return s.empty() || s == "reference"; }

/// True when @p s is the reference or a map of it ("sphere", "spheroid:R", "red_cell"),
/// which fits any reference mesh; false for a mesh (a file or a mesh spec) of its own.
inline bool is_mapped_shape(const std::string& s)
{
  return is_reference_shape(s) || s == "sphere" || s == "red_cell" || s.rfind("spheroid:", 0) == 0;
}

} // namespace capsule::mesh
