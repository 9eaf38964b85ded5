#include "wall/dolfinx_surface.h"

#include <dolfinx/common/IndexMap.h>
#include <dolfinx/fem/CoordinateElement.h>
#include <dolfinx/fem/DofMap.h>
#include <dolfinx/graph/AdjacencyList.h>
#include <dolfinx/mesh/Topology.h>
#include <dolfinx/mesh/cell_types.h>

#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>

namespace capsule::wall
{

std::shared_ptr<dolfinx::mesh::Mesh> create_dolfinx_surface(const mesh::SurfaceMesh& m)
{
  const std::size_t nt = m.num_triangles();
  std::vector<std::int64_t> cells(m.triangles.begin(), m.triangles.end());
  std::vector<std::int32_t> offsets(nt + 1);
  for (std::size_t t = 0; t <= nt; ++t)
    offsets[t] = static_cast<std::int32_t>(3 * t);
  dolfinx::graph::AdjacencyList<std::int64_t> adj(std::move(cells), std::move(offsets));
  dolfinx::fem::CoordinateElement element(dolfinx::mesh::CellType::triangle, 1);
  auto dm = std::make_shared<dolfinx::mesh::Mesh>(dolfinx::mesh::create_mesh(
      MPI_COMM_WORLD, adj, element, m.x, {m.num_nodes(), 3},
      dolfinx::mesh::GhostMode::shared_facet));
  dm->topology_mutable().create_entities(1);
  dm->topology_mutable().create_connectivity(1, 2);
  dm->topology_mutable().create_entity_permutations();
  return dm;
}

std::vector<std::int32_t> node_dofs(const dolfinx::mesh::Mesh& dmesh,
                                    const dolfinx::fem::FunctionSpace& V,
                                    std::size_t num_nodes)
{
  const auto& input = dmesh.geometry().input_global_indices();
  const auto& gdofmap = dmesh.geometry().dofmap();
  const auto& dofmap = *V.dofmap();
  const std::int32_t ncells = dmesh.topology().index_map(2)->size_local();
  std::vector<std::int32_t> out(num_nodes, -1);
  for (std::int32_t c = 0; c < ncells; ++c)
  {
    auto gn = gdofmap.links(c);
    auto dn = dofmap.cell_dofs(c);
    if (dn.size() != 3)
      throw std::logic_error("node_dofs: not a P1 space (" + std::to_string(dn.size())
                             + " dofs per cell, bs " + std::to_string(dofmap.bs()) + ")");
    for (std::size_t k = 0; k < 3; ++k)
      out[input[gn[k]]] = dn[k];
  }
  if (std::find(out.begin(), out.end(), -1) != out.end())
    throw std::runtime_error("node_dofs: a reference node has no dof");
  return out;
}

std::vector<std::int32_t> cell_to_triangle(const dolfinx::mesh::Mesh& dmesh,
                                           const mesh::SurfaceMesh& m)
{
  std::map<std::array<std::int64_t, 3>, std::int32_t> by_nodes;
  for (std::size_t t = 0; t < m.num_triangles(); ++t)
  {
    std::array<std::int64_t, 3> k{m.triangles[3 * t], m.triangles[3 * t + 1],
                                  m.triangles[3 * t + 2]};
    std::sort(k.begin(), k.end());
    by_nodes[k] = static_cast<std::int32_t>(t);
  }
  const auto& input = dmesh.geometry().input_global_indices();
  const auto& gdofmap = dmesh.geometry().dofmap();
  const std::int32_t ncells = dmesh.topology().index_map(2)->size_local();
  std::vector<std::int32_t> out(ncells);
  for (std::int32_t c = 0; c < ncells; ++c)
  {
    auto gn = gdofmap.links(c);
    std::array<std::int64_t, 3> k{input[gn[0]], input[gn[1]], input[gn[2]]};
    std::sort(k.begin(), k.end());
    out[c] = by_nodes.at(k);
  }
  return out;
}

} // namespace capsule::wall
