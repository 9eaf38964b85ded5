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

namespace
{
/// Deterministic graph partition: node g of N goes to rank g nparts / N (contiguous
/// blocks of the input triangle order), with the owners of its graph neighbours as the
/// ghost ranks. PT-SCOTCH (DOLFINx's default) gave a different partition from one run
/// to the next here, and with it a different summation order in the assembly: MPI runs
/// (and runs resumed from a checkpoint) then agreed only to rounding.
dolfinx::graph::AdjacencyList<std::int32_t>
block_partition(MPI_Comm comm, int nparts, const dolfinx::graph::AdjacencyList<std::int64_t>& g,
                bool ghosting)
{
  std::int64_t n_local = g.num_nodes(), offset = 0, n_global = 0;
  MPI_Exscan(&n_local, &offset, 1, MPI_INT64_T, MPI_SUM, comm);
  MPI_Allreduce(&n_local, &n_global, 1, MPI_INT64_T, MPI_SUM, comm);
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  if (rank == 0)
    offset = 0;
  auto owner = [&](std::int64_t k)
  { return static_cast<std::int32_t>(k * nparts / std::max<std::int64_t>(n_global, 1)); };
  std::vector<std::int32_t> dests, offsets(1, 0);
  for (std::int32_t i = 0; i < g.num_nodes(); ++i)
  {
    const std::int32_t own = owner(offset + i);
    dests.push_back(own);
    if (ghosting)
    {
      std::vector<std::int32_t> ghosts;
      for (std::int64_t nb : g.links(i))
        if (owner(nb) != own)
          ghosts.push_back(owner(nb));
      std::sort(ghosts.begin(), ghosts.end());
      ghosts.erase(std::unique(ghosts.begin(), ghosts.end()), ghosts.end());
      dests.insert(dests.end(), ghosts.begin(), ghosts.end());
    }
    offsets.push_back(static_cast<std::int32_t>(dests.size()));
  }
  return dolfinx::graph::AdjacencyList<std::int32_t>(std::move(dests), std::move(offsets));
}
} // namespace

std::shared_ptr<dolfinx::mesh::Mesh> create_dolfinx_surface(const mesh::SurfaceMesh& m,
                                                            MPI_Comm comm)
{
  // Rank 0 passes the whole mesh, the partitioner distributes it.
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  const std::size_t nt = rank == 0 ? m.num_triangles() : 0;
  const std::size_t npt = m.nodes_per_triangle();
  std::vector<std::int64_t> cells(npt * nt);
  // Six-node triangles: ours are (v0, v1, v2, m01, m12, m20) (gmsh/VTK); DOLFINx's P2
  // geometry lists the edges in basix order, edge k opposite vertex k: (m12, m20, m01).
  const int to_dolfinx[6] = {0, 1, 2, 4, 5, 3};
  for (std::size_t t = 0; t < nt; ++t)
    for (std::size_t k = 0; k < npt; ++k)
      cells[npt * t + k] = m.triangles[npt * t + to_dolfinx[k]];
  std::vector<std::int32_t> offsets(nt + 1);
  for (std::size_t t = 0; t <= nt; ++t)
    offsets[t] = static_cast<std::int32_t>(npt * t);
  dolfinx::graph::AdjacencyList<std::int64_t> adj(std::move(cells), std::move(offsets));
  dolfinx::fem::CoordinateElement element(dolfinx::mesh::CellType::triangle, m.order);
  auto dm = std::make_shared<dolfinx::mesh::Mesh>(dolfinx::mesh::create_mesh(
      comm, adj, element,
      std::span<const double>(m.x.data(), rank == 0 ? m.x.size() : 0),
      {rank == 0 ? m.num_nodes() : 0, 3},
      dolfinx::mesh::GhostMode::shared_facet,
      dolfinx::mesh::create_cell_partitioner(&block_partition)));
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
    // P1 on flat or P2 on curved triangles: the space's cell dofs sit on the geometry
    // nodes, in the same (basix) layout.
    if (dn.size() != gn.size())
      throw std::logic_error("node_dofs: the space (" + std::to_string(dn.size())
                             + " dofs per cell, bs " + std::to_string(dofmap.bs())
                             + ") is not the mesh's Lagrange space ("
                             + std::to_string(gn.size()) + " nodes per cell)");
    for (std::size_t k = 0; k < dn.size(); ++k)
      out[input[gn[k]]] = dn[k];
  }
  int size = 1;
  MPI_Comm_size(dmesh.comm(), &size);
  if (size == 1 && std::find(out.begin(), out.end(), -1) != out.end())
    throw std::runtime_error("node_dofs: a reference node has no dof");
  return out;
}

std::vector<std::int32_t> cell_to_triangle(const dolfinx::mesh::Mesh& dmesh,
                                           const mesh::SurfaceMesh& m)
{
  std::map<std::array<std::int64_t, 3>, std::int32_t> by_nodes;
  const std::size_t npt = m.nodes_per_triangle();
  for (std::size_t t = 0; t < m.num_triangles(); ++t)
  {
    std::array<std::int64_t, 3> k{m.triangles[npt * t], m.triangles[npt * t + 1],
                                  m.triangles[npt * t + 2]};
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

RotationPoints rotation_points(const dolfinx::mesh::Mesh& dmesh,
                               const dolfinx::fem::FunctionSpace& Vtheta)
{
  const auto& input = dmesh.geometry().input_global_indices();
  const auto& gdofmap = dmesh.geometry().dofmap();
  const std::int32_t ncells = dmesh.topology().index_map(2)->size_local();
  std::array<std::shared_ptr<dolfinx::fem::FunctionSpace>, 3> comp;
  for (int k = 0; k < 3; ++k)
    comp[k] = Vtheta.sub({k});
  // Local edge e of a triangle joins the two vertices other than e (basix numbering).
  const int edge_vertices[3][2] = {{1, 2}, {0, 2}, {0, 1}};
  RotationPoints rp;
  std::map<std::int32_t, std::size_t> seen;
  for (std::int32_t c = 0; c < ncells; ++c)
  {
    auto gn = gdofmap.links(c);
    std::array<std::span<const std::int32_t>, 3> d;
    for (int k = 0; k < 3; ++k)
      d[k] = comp[k]->dofmap()->cell_dofs(c);
    for (std::size_t j = 0; j < d[0].size(); ++j)
    {
      if (seen.count(d[0][j]))
        continue;
      seen[d[0][j]] = rp.dofs.size();
      rp.dofs.push_back({d[0][j], d[1][j], d[2][j]});
      std::int32_t a, b;
      if (j < 3)
        a = b = static_cast<std::int32_t>(input[gn[j]]);
      else if (j < 6)
      {
        a = static_cast<std::int32_t>(input[gn[edge_vertices[j - 3][0]]]);
        b = static_cast<std::int32_t>(input[gn[edge_vertices[j - 3][1]]]);
      }
      else
        throw std::logic_error("rotation_points: only P1 and P2 rotation spaces");
      rp.nodes.push_back({a, b});
    }
  }
  return rp;
}

} // namespace capsule::wall
