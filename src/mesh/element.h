// The element kinds of the surface mesh, named once (issue 19): what the rest of the code
// asks of an element order is read from its descriptor, not from `order == 2` tests.
#pragma once

#include "mesh/quadratic_triangle.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace capsule::mesh
{

/// A Lagrange triangle of the surface mesh.
struct Element
{
  int order;                      ///< polynomial order of the geometry and load: 1 or 2
  const char* name;               ///< capsule.element: "p1" or "p2"
  std::size_t nodes_per_triangle; ///< 3 (vertices) or 6 (vertices v0 v1 v2, mid-edges m01 m12 m20)
  const char* xdmf_topology;      ///< XDMF TopologyType: "Triangle" or "Triangle_6"
  /// Node spacing over the Table I mesh size dx (the vertex mesh's): 1, or 1/2 for the
  /// mid-edge nodes; the Eq. 19 time step is taken at this spacing.
  double node_spacing;
  const char* label;              ///< appended to the mesh name in messages: "" or " P2"
  /// Flat three-node triangles per element that draw it (sections, profiles, XDMF
  /// frames, the wrinkles' reference): 1, or the 4 of flat_refinement.
  int flat_sub_triangles;
  const char* description;        ///< for messages: "" or " (six-node triangles)"
};

/// The elements this build has: P1 (flat three-node) and P2 (curved six-node) triangles.
inline const std::array<Element, 2>& elements()
{
  static const std::array<Element, 2> e{
      {{1, "p1", 3, "Triangle", 1.0, "", 1, ""},
       {2, "p2", 6, "Triangle_6", 0.5, " P2", 4, " (six-node triangles)"}}};
  return e;
}

/// The element of @p order. Throws std::invalid_argument for another order.
inline const Element& element(int order)
{
  for (const auto& e : elements())
    if (e.order == order)
      return e;
  throw std::invalid_argument("no element of order " + std::to_string(order) + " (1 or 2)");
}

/// The element named @p name (capsule.element). Throws std::invalid_argument otherwise.
inline const Element& element_named(const std::string& name)
{
  for (const auto& e : elements())
    if (name == e.name)
      return e;
  throw std::invalid_argument("no element named '" + name + "' (p1 or p2)");
}

/// The element with @p nodes nodes per triangle. Throws std::invalid_argument otherwise.
inline const Element& element_with_nodes(std::size_t nodes)
{
  for (const auto& e : elements())
    if (e.nodes_per_triangle == nodes)
      return e;
  throw std::invalid_argument("no element with " + std::to_string(nodes) + " nodes per triangle");
}

/// The flat three-node triangles that draw the triangles @p tri of @p order: @p tri
/// itself for P1, the four flat sub-triangles of each six-node triangle for P2.
inline std::vector<std::int32_t> flat_triangles(std::span<const std::int32_t> tri, int order)
{
  if (element(order).flat_sub_triangles == 1)
    return {tri.begin(), tri.end()};
  return flat_refinement(tri);
}

} // namespace capsule::mesh
