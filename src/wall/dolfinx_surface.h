// DOLFINx side of a SurfaceMesh: the manifold mesh and the maps between the reference
// node/triangle order and DOLFINx's. Included only by wall .cpp files (DOLFINx heavy).
#pragma once

#include "mesh/surface_mesh.h"

#include <dolfinx/fem/FunctionSpace.h>
#include <dolfinx/mesh/Mesh.h>

#include <array>
#include <memory>
#include <vector>

namespace capsule::wall
{

/// Triangle mesh with gdim 3 built from @p m (node and vertex order kept per cell), with
/// edges, edge-cell connectivity and entity permutations created for dS/ds integrals.
/// Collective on @p comm: its rank 0's @p m is distributed over its ranks (MPI_COMM_SELF:
/// every rank holds the whole mesh, as a serial run does).
std::shared_ptr<dolfinx::mesh::Mesh> create_dolfinx_surface(const mesh::SurfaceMesh& m,
                                                            MPI_Comm comm = MPI_COMM_WORLD);

/// Six-node triangles (m.order = 2) give a P2 coordinate element.
/// For the mesh's Lagrange space (P1 on flat, P2 on six-node triangles; or such a
/// sub-space of a mixed space) @p V on @p dmesh: the entry of
/// V's cell dofmap that sits on each reference node (size num_nodes). For a blocked
/// space this is a block index; for a sub-space, an index into the parent's array.
/// With more than one rank, nodes not on this rank's cells get -1.
std::vector<std::int32_t> node_dofs(const dolfinx::mesh::Mesh& dmesh,
                                    const dolfinx::fem::FunctionSpace& V,
                                    std::size_t num_nodes);

/// Reference triangle of every local DOLFINx cell.
std::vector<std::int32_t> cell_to_triangle(const dolfinx::mesh::Mesh& dmesh,
                                           const mesh::SurfaceMesh& m);

/// Interpolation points of a (P1 or P2) vector rotation space: the three full dofs of
/// each point and the reference nodes it sits on ((a, a) at node a, (a, b) at the
/// midpoint of edge ab).
struct RotationPoints
{
  std::vector<std::array<std::int32_t, 3>> dofs;
  std::vector<std::array<std::int32_t, 2>> nodes;
};

/// Rotation points of the vector sub-space @p Vtheta (3 components) of a mixed space.
RotationPoints rotation_points(const dolfinx::mesh::Mesh& dmesh,
                               const dolfinx::fem::FunctionSpace& Vtheta);

} // namespace capsule::wall
