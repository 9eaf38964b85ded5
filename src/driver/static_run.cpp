#include "driver/static_run.h"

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
struct Probe
{
  std::string name, group;
  std::array<double, 3> direction{0, 0, 1};
  std::optional<double> reference;
};

/// Check the keys of each table of the array at @p key.
const toml::array* table_array(io::TomlReader& r, const std::string& key,
                               const std::set<std::string>& allowed)
{
  const toml::node* n = r.find(key);
  if (!n)
    return nullptr;
  const auto* a = n->as_array();
  if (!a || !a->is_array_of_tables())
    r.fail(key, "must be an array of tables ([[" + key + "]])");
  for (std::size_t i = 0; i < a->size(); ++i)
    for (const auto& [k, v] : *(*a)[i].as_table())
      if (!allowed.count(std::string(k.str())))
        r.fail(key + "[" + std::to_string(i) + "]." + std::string(k.str()), "is not a known key");
  return a;
}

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

std::array<double, 3> vec3(io::TomlReader& r, const toml::node& n, const std::string& key)
{
  const auto* a = n.as_array();
  std::array<double, 3> v{};
  if (!a || a->size() != 3)
    r.fail(key, "must be an array of three numbers");
  for (std::size_t i = 0; i < 3; ++i)
  {
    auto x = (*a)[i].value<double>();
    if (!x)
      r.fail(key, "must be an array of three numbers");
    if (!std::isfinite(*x))
      r.fail(key, "has a non-finite entry");
    v[i] = *x;
  }
  return v;
}
} // namespace

std::string static_scene_help()
{
  return R"(Static scene keys:
  mesh.file             gmsh .geo/.msh with physical groups (relative to the scene)
  mesh.parameters       table of ONELAB numbers for the .geo, e.g. { N = 16 }
  mesh.closed           the surface is closed (checked, oriented outward)   [false]
  shell.tying           mitc3 | duran_liberman | untied                     [mitc3]
  shell.thickness, shell.E, shell.nu, shell.shear_factor (kappa)   [-, -, 0.3, 5/6]
  loads.area_force      force per unit area [fx, fy, fz]                 [0, 0, 0]
  loads.pressure        pressure along the triangle normals                   [0]
  [[loads.point]]       group = "...", force = [fx, fy, fz] (at each node of the group)
  [[constraint]]        group = "...", fix = ["ux", "uy", "uz", "rotations"],
                        symmetry = "x" | "y" | "z" (plane x = const, etc.)
  [[probe]]             name, group (one node), direction = [dx, dy, dz], reference
  solver.newton_iterations  1 = linear (small displacement) solution          [1]
  output.dir            output directory (--out overrides it)        [out/static]
)";
}

int run_static(const std::string& path, const std::vector<std::string>& overrides,
               const std::string& out_dir_override, std::ostream& log)
{
  auto t0 = std::chrono::steady_clock::now();
  toml::table root = io::parse_toml_file(path);
  for (const auto& ov : overrides)
    io::apply_override(root, ov);
  std::string where = path + (overrides.empty() ? "" : " (with --set)");
  io::TomlReader r{root, where, {}};

  std::string mesh_file, tying = "mitc3", out_dir = "out/static";
  bool closed = false;
  r.string("mesh.file", mesh_file);
  if (mesh_file.empty())
    r.fail("mesh.file", "is required");
  r.boolean("mesh.closed", closed);
  std::map<std::string, double> mesh_params;
  if (const toml::node* n = r.find("mesh.parameters"))
  {
    if (!n->is_table())
      r.fail("mesh.parameters", "must be a table of numbers");
    for (const auto& [k, v] : *n->as_table())
    {
      auto x = v.value<double>();
      if (!x)
        r.fail("mesh.parameters." + std::string(k.str()), "must be a number");
      mesh_params[std::string(k.str())] = *x;
      r.used.insert("mesh.parameters." + std::string(k.str()));
    }
  }
  wall::ShellMaterial mat;
  mat.thickness = -1;
  mat.E = -1;
  r.string("shell.tying", tying);
  if (tying != "mitc3" && tying != "untied" && tying != "duran_liberman")
    r.fail("shell.tying",
           "= \"" + tying + "\": expected \"mitc3\", \"duran_liberman\" or \"untied\"");
  r.number("shell.thickness", mat.thickness, 0, INFINITY, true);
  r.number("shell.E", mat.E, 0, INFINITY, true);
  r.number("shell.nu", mat.nu, -1, 0.5, true);
  r.number("shell.shear_factor", mat.shear_factor, 0, INFINITY, true);
  if (mat.thickness <= 0)
    r.fail("shell.thickness", "is required");
  if (mat.E <= 0)
    r.fail("shell.E", "is required");
  wall::StaticLoads loads;
  r.vector3("loads.area_force", loads.area_force);
  for (double f : loads.area_force)
    if (!std::isfinite(f))
      r.fail("loads.area_force", "has a non-finite entry");
  r.number("loads.pressure", loads.pressure, -INFINITY, INFINITY, false);
  int newton = 1;
  r.integer("solver.newton_iterations", newton, 1, 100);
  r.string("output.dir", out_dir);
  const auto* points = table_array(r, "loads.point", {"group", "force"});
  const auto* cons = table_array(r, "constraint", {"group", "fix", "symmetry"});
  const auto* probes_t = table_array(r, "probe", {"name", "group", "direction", "reference"});
  r.reject_unknown("capsule static --help");

  // Mesh.
  std::filesystem::path mp(mesh_file);
  if (mp.is_relative())
    mp = (std::filesystem::path(path).parent_path() / mp).lexically_normal();
  if (!mesh_params.empty())
  {
    // A parameter the .geo never reads would be silently ignored: refuse it.
    if (mp.extension() != ".geo")
      r.fail("mesh.parameters", "only applies to a .geo file (" + mp.string() + " is not one)");
    std::ifstream g(mp);
    const std::string geo((std::istreambuf_iterator<char>(g)), std::istreambuf_iterator<char>());
    for (const auto& [k, v] : mesh_params)
      if (geo.find("\"Parameters/" + k + "\"") == std::string::npos)
        r.fail("mesh.parameters." + k, "is not a parameter of " + mp.string()
                                           + " (it defines none named \"Parameters/" + k + "\")");
  }
  mesh::SurfaceMesh m;
  try
  {
    m = mesh::read_gmsh_surface(mp.string(), mesh_params);
    mesh::check_surface_mesh(m, closed);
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

  for (std::size_t i = 0; points && i < points->size(); ++i)
  {
    const auto& t = *(*points)[i].as_table();
    std::string key = "loads.point[" + std::to_string(i) + "]";
    auto g = t["group"].value<std::string>();
    if (!g || !t["force"])
      r.fail(key, "needs group = \"...\" and force = [fx, fy, fz]");
    loads.points.push_back({group_nodes(m, where, key + ".group", *g),
                            vec3(r, *t["force"].node(), key + ".force")});
  }
  std::vector<wall::NodeConstraint> constraints;
  for (std::size_t i = 0; cons && i < cons->size(); ++i)
  {
    const auto& t = *(*cons)[i].as_table();
    std::string key = "constraint[" + std::to_string(i) + "]";
    auto g = t["group"].value<std::string>();
    if (!g)
      r.fail(key, "needs group = \"...\"");
    wall::NodeConstraint c;
    c.nodes = group_nodes(m, where, key + ".group", *g);
    if (t["fix"] && !t["fix"].as_array())
      r.fail(key + ".fix", "must be an array, e.g. fix = [\"uy\"]");
    if (t["symmetry"] && !t["symmetry"].is_string())
      r.fail(key + ".symmetry", "must be \"x\", \"y\" or \"z\"");
    if (!t["fix"] && !t["symmetry"])
      r.fail(key, "fixes nothing: give fix = [...] or symmetry = \"x\" | \"y\" | \"z\"");
    if (const auto* fix = t["fix"].as_array())
      for (const auto& f : *fix)
      {
        auto s = f.value<std::string>();
        if (s == "ux" || s == "uy" || s == "uz")
          c.fix_u[(*s)[1] - 'x'] = true;
        else if (s == "rotations")
          c.fix_rotations = true;
        else
          r.fail(key + ".fix", "entries must be \"ux\", \"uy\", \"uz\" or \"rotations\"");
      }
    if (auto s = t["symmetry"].value<std::string>())
    {
      if (*s != "x" && *s != "y" && *s != "z")
        r.fail(key + ".symmetry", "must be \"x\", \"y\" or \"z\"");
      c.symmetry_axis = (*s)[0] - 'x';
    }
    constraints.push_back(c);
  }
  std::vector<Probe> probes;
  for (std::size_t i = 0; probes_t && i < probes_t->size(); ++i)
  {
    const auto& t = *(*probes_t)[i].as_table();
    std::string key = "probe[" + std::to_string(i) + "]";
    Probe p;
    auto name = t["name"].value<std::string>();
    auto g = t["group"].value<std::string>();
    if (!name || !g)
      r.fail(key, "needs name and group");
    p.name = *name;
    p.group = *g;
    if (group_nodes(m, where, key + ".group", p.group).size() != 1)
      r.fail(key + ".group", "must name a group of exactly one node");
    if (t["direction"])
    {
      p.direction = vec3(r, *t["direction"].node(), key + ".direction");
      if (p.direction[0] == 0 && p.direction[1] == 0 && p.direction[2] == 0)
        r.fail(key + ".direction", "is the zero vector");
    }
    if (auto ref = t["reference"].value<double>())
      p.reference = *ref;
    probes.push_back(p);
  }
  if (!out_dir_override.empty())
    out_dir = out_dir_override;
  if (constraints.empty())
    r.fail("constraint", "none given: the shell's rigid-body motions make the stiffness "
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
