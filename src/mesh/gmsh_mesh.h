// Surface meshes from gmsh: a .geo meshed through the gmsh C++ API, or a .msh file.
#pragma once

#include "mesh/surface_mesh.h"

#include <string>

namespace capsule::mesh
{

/// Read the 3-node triangles of @p path (.geo: meshed in 2D by gmsh; .msh: read).
/// Throws MeshError naming the file when it has no triangles, higher-order or
/// quadrilateral surface elements, or gmsh cannot read it. The mesh is not checked.
SurfaceMesh read_gmsh_surface(const std::string& path);

} // namespace capsule::mesh
