#include "driver/static_run.h"

#include "driver/static_scene.h"

#include <cmath>
#include <fstream>
#include <iterator>

#include "io/output.h"
#include "io/toml_reader.h"
#include "io/xdmf_writer.h"
#include "mesh/gmsh_mesh.h"
#include "mesh/surface_mesh.h"
#include "wall/shell_static.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>

namespace capsule::driver
{
namespace
{
const std::vector<std::int32_t>& group_nodes(const mesh::SurfaceMesh& m,
                                             const std::string& where,
                                             const std::string& key, const std::string& g)
{
  auto it = m.node_groups.find(g);
  if (it == m.node_groups.end())
  {
    std::string names;
    for (const auto& [k, v] : m.node_groups)
      names += (names.empty() ? "" : ", ") + k;
    throw io::SceneError(where + ": key '" + key + "' names group '" + g
                         + "', which mesh '" + m.source + "' does not have (groups: "
                         + (names.empty() ? "none" : names) + ")");
  }
  return it->second;
}
} // namespace

int run_static(const std::string& path, const std::vector<std::string>& overrides,
               const std::string& out_dir_override, std::ostream& log)
{
  auto t0 = std::chrono::steady_clock::now();
  const StaticScene sc = load_static_scene(path, overrides);
  const std::string& where = sc.where;
  const auto& mesh_params = sc.mesh_parameters;
  const std::string& tying = sc.tying;
  auto fail = [&](const std::string& key, const std::string& what)
  { throw io::SceneError(where + ": key '" + key + "' " + what); };
  wall::ShellMaterial mat;
  mat.thickness = sc.thickness, mat.E = sc.E, mat.nu = sc.nu, mat.shear_factor = sc.shear_factor;
  wall::StaticLoads loads;
  loads.area_force = sc.area_force;
  loads.pressure = sc.pressure;
  const int newton = sc.newton_iterations;
  std::string out_dir = sc.out_dir;

  // Mesh.
  std::filesystem::path mp(sc.mesh_file);
  if (mp.is_relative())
    mp = (std::filesystem::path(path).parent_path() / mp).lexically_normal();
  if (!mesh_params.empty())
  {
    // A parameter the .geo never reads would be silently ignored: refuse it.
    if (mp.extension() != ".geo")
      fail("mesh.parameters", "only applies to a .geo file (" + mp.string() + " is not one)");
    std::ifstream g(mp);
    const std::string geo((std::istreambuf_iterator<char>(g)), std::istreambuf_iterator<char>());
    for (const auto& [k, v] : mesh_params)
      if (geo.find("\"Parameters/" + k + "\"") == std::string::npos)
        fail("mesh.parameters." + k, "is not a parameter of " + mp.string()
                                           + " (it defines none named \"Parameters/" + k + "\")");
  }
  mesh::SurfaceMesh m;
  try
  {
    m = mesh::read_gmsh_surface(mp.string(), mesh_params);
    mesh::check_surface_mesh(m, sc.closed);
  }
  catch (const std::runtime_error& e)
  {
    if (mesh_params.empty())
      throw;
    // The parameters made this mesh: say which (issue 20: N = 0 gave "a closed surface
    // needs at least 4" for an open roof).
    std::string given;
    for (const auto& [k, v] : mesh_params)
      given += fmt::format("{}{} = {:g}", given.empty() ? "" : ", ", k, v);
    throw std::runtime_error(fmt::format("{}: mesh.parameters {{ {} }}: {}", path, given, e.what()));
  }

  for (const auto& p : sc.point_loads)
    loads.points.push_back({group_nodes(m, where, p.key + ".group", p.group), p.force});
  std::vector<wall::NodeConstraint> constraints;
  for (const auto& c : sc.constraints)
  {
    wall::NodeConstraint nc;
    nc.nodes = group_nodes(m, where, c.key + ".group", c.group);
    nc.fix_u = c.fix_u;
    nc.fix_rotations = c.fix_rotations;
    nc.symmetry_axis = c.symmetry_axis;
    constraints.push_back(nc);
  }
  for (const auto& p : sc.probes)
    if (group_nodes(m, where, p.key + ".group", p.group).size() != 1)
      fail(p.key + ".group", "must name a group of exactly one node");
  const auto& probes = sc.probes;
  if (!out_dir_override.empty())
    out_dir = out_dir_override;
  if (constraints.empty())
    fail("constraint", "none given: the shell's rigid-body motions make the stiffness "
                         "singular; add [[constraint]] tables (fix or symmetry)");

  // Solve.
  auto res = wall::solve_shell_static(
      m,
      tying == "mitc3"    ? wall::ShellTying::mitc3
      : tying == "untied" ? wall::ShellTying::untied
                          : wall::ShellTying::duran_liberman,
      mat,
      constraints, loads, newton);
  {
    // A stiffness left singular by the constraints shows as huge or non-finite values.
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (std::size_t i = 0; i < m.num_nodes(); ++i)
      for (int d = 0; d < 3; ++d)
        lo[d] = std::min(lo[d], m.x[3 * i + d]), hi[d] = std::max(hi[d], m.x[3 * i + d]);
    const double size = std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    double umax = 0;
    bool finite = true;
    for (double u : res.displacement)
      finite = finite && std::isfinite(u), umax = std::max(umax, std::abs(u));
    if (!finite || umax > 1e3 * size)
      throw io::SceneError(where + ": the solution is unbounded (max |u| = " + std::to_string(umax)
                           + " for a mesh of size " + std::to_string(size)
                           + "): the constraints leave a rigid-body motion free (singular "
                             "stiffness); fix more components or add symmetry planes");
  }
  double seconds
      = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::filesystem::create_directories(out_dir);
  nlohmann::json j;
  j["mesh"] = m.source;
  j["mesh_parameters"] = mesh_params;
  j["n_elements"] = m.num_triangles();
  j["n_nodes"] = m.num_nodes();
  j["n_dofs"] = res.num_dofs;
  j["tying"] = tying;
  j["thickness"] = mat.thickness;
  j["newton_iterations"] = res.newton_iterations;
  j["wall_seconds"] = seconds;
  log << fmt::format("capsule static: {} ({} triangles, {} dofs), {}, t = {}: ", m.source,
                     m.num_triangles(), res.num_dofs, tying, mat.thickness);
  for (const auto& p : probes)
  {
    auto i = m.node_groups.at(p.group)[0];
    double dn = std::sqrt(p.direction[0] * p.direction[0] + p.direction[1] * p.direction[1]
                          + p.direction[2] * p.direction[2]);
    double v = 0;
    for (int k = 0; k < 3; ++k)
      v += res.displacement[3 * i + k] * p.direction[k] / dn;
    auto& jp = j["probes"][p.name];
    jp["value"] = v;
    jp["node"] = m.tag(i);
    log << fmt::format("{} = {:.6g}", p.name, v);
    if (p.reference)
    {
      jp["reference"] = *p.reference;
      jp["ratio"] = v / *p.reference;
      log << fmt::format(" (reference {:.6g}, ratio {:.4f})", *p.reference, v / *p.reference);
    }
    log << "  ";
  }
  log << "\n";
  io::write_json_atomically((std::filesystem::path(out_dir) / "summary.json").string(), j);
  io::XdmfWriter xw(out_dir, "fields", m.triangles, m.num_nodes());
  std::vector<double> xdef(m.x);
  xw.begin_frame(0.0, m.x);
  xw.node_field("displacement", res.displacement, 3);
  xw.end_frame();
  return 0;
}

} // namespace capsule::driver
