#include "mesh/gmsh_mesh.h"

#include <filesystem>
#include <gmsh.h>
#include <unordered_map>

namespace capsule::mesh
{
namespace
{
/// gmsh's logged errors and warnings (gmsh::logger::start), as "; gmsh says: ...".
std::string gmsh_errors()
{
  std::vector<std::string> log;
  try
  {
    gmsh::logger::get(log);
  }
  catch (...)
  {
    return "";
  }
  std::string out;
  for (const auto& l : log)
    if (l.rfind("Error", 0) == 0 || l.rfind("Warning", 0) == 0)
      out += (out.empty() ? "; gmsh says: " : " | ") + l.substr(0, 200);
  return out;
}
} // namespace

SurfaceMesh read_gmsh_surface(const std::string& path,
                              const std::map<std::string, double>& parameters)
{
  if (!std::filesystem::exists(path))
    throw MeshError("mesh file '" + path + "' does not exist");
  if (!std::filesystem::is_regular_file(path))
    throw MeshError("mesh file '" + path + "' is not a regular file (a directory?)");
  auto ext = std::filesystem::path(path).extension().string();
  if (ext != ".geo" && ext != ".msh")
    throw MeshError("mesh file '" + path + "': expected a .geo or .msh file");

  SurfaceMesh m;
  m.source = path;
  gmsh::initialize(0, nullptr, false);
  try
  {
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.Verbosity", 1);
    gmsh::logger::start(); // keep gmsh's own messages for the error text
    for (const auto& [k, v] : parameters)
      gmsh::onelab::setNumber("Parameters/" + k, {v});
    gmsh::open(path);
    if (ext == ".geo")
    {
      gmsh::model::mesh::generate(2);
    }
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> tags, nodes;
    gmsh::model::mesh::getElements(types, tags, nodes, 2);
    std::vector<std::size_t> tri_nodes;
    for (std::size_t k = 0; k < types.size(); ++k)
    {
      if (types[k] == 2)
        tri_nodes.insert(tri_nodes.end(), nodes[k].begin(), nodes[k].end());
      else
      {
        std::string name;
        int dim, order, nn, npv;
        std::vector<double> lc;
        gmsh::model::mesh::getElementProperties(types[k], name, dim, order, nn, lc, npv);
        throw MeshError("mesh file '" + path + "' has surface elements of type '" + name
                        + "'; Capsule needs 3-node triangles (Mesh.ElementOrder = 1, "
                          "no recombination)");
      }
    }
    if (tri_nodes.empty())
      throw MeshError("mesh file '" + path + "' contains no triangles");
    std::vector<std::size_t> node_tags;
    std::vector<double> coord, param;
    gmsh::model::mesh::getNodes(node_tags, coord, param, -1, -1, false, false);
    std::unordered_map<std::size_t, std::int32_t> index;
    for (std::size_t i = 0; i < node_tags.size(); ++i)
      index.emplace(node_tags[i], static_cast<std::int32_t>(i));
    m.x = coord;
    m.node_tags.assign(node_tags.begin(), node_tags.end());
    m.triangles.reserve(tri_nodes.size());
    for (auto t : tri_nodes)
    {
      auto it = index.find(t);
      if (it == index.end())
        throw MeshError("mesh file '" + path + "': triangle refers to unknown node "
                        + std::to_string(t));
      m.triangles.push_back(it->second);
    }
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups);
    for (const auto& [dim, tag] : groups)
    {
      std::string name;
      gmsh::model::getPhysicalName(dim, tag, name);
      if (name.empty())
        name = std::to_string(dim) + ":" + std::to_string(tag);
      std::vector<std::size_t> gnodes;
      std::vector<double> gcoord;
      gmsh::model::mesh::getNodesForPhysicalGroup(dim, tag, gnodes, gcoord);
      auto& dst = m.node_groups[name];
      for (auto t : gnodes)
        if (auto it = index.find(t); it != index.end())
          dst.push_back(it->second);
    }
  }
  catch (const MeshError&)
  {
    gmsh::finalize();
    throw;
  }
  catch (const std::exception& e)
  {
    const std::string log = gmsh_errors();
    gmsh::finalize();
    throw MeshError("mesh file '" + path + "': gmsh failed: " + e.what() + log);
  }
  catch (...)
  {
    const std::string log = gmsh_errors();
    gmsh::finalize();
    throw MeshError("mesh file '" + path + "': gmsh could not read it" + log);
  }
  gmsh::finalize();
  return m;
}

} // namespace capsule::mesh
