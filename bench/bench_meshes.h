// The meshes of the benchmarks (issue 4): N_E = 1280, 5120, 20480 (icosphere),
// 8192 (octasphere), all Table I meshes of the unit sphere.
#pragma once

#include "mesh/sphere_mesh.h"

namespace capsule::bench
{
/// The sphere mesh with @p ne triangles (1280, 5120, 8192; anything else: 20480).
inline mesh::SurfaceMesh mesh_with(int ne)
{
  switch (ne)
  {
  case 1280:
    return mesh::icosphere(3);
  case 5120:
    return mesh::icosphere(4);
  case 8192:
    return mesh::octasphere(5);
  default:
    return mesh::icosphere(5);
  }
}
} // namespace capsule::bench
