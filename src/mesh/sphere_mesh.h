// Subdivided icosahedron/octahedron spheres (Table I of the paper).
#pragma once

#include "mesh/surface_mesh.h"

namespace capsule::mesh
{

/// Sphere of radius @p radius from an icosahedron whose triangles are split in four
/// @p levels times, every new node projected on the sphere: 20 * 4^levels triangles.
SurfaceMesh icosphere(int levels, double radius = 1.0);

/// Same from an octahedron: 8 * 4^levels triangles.
SurfaceMesh octasphere(int levels, double radius = 1.0);

} // namespace capsule::mesh
