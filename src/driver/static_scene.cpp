#include "driver/static_scene.h"

#include "io/key_table.h"
#include "io/scene.h"
#include "io/toml_reader.h"

#include <cmath>
#include <fmt/format.h>
#include <set>

namespace capsule::driver
{
namespace
{
using K = io::Key<StaticScene>;
using io::TomlReader;

/// The tables of the array of tables at @p key, each with keys from @p allowed only.
const toml::array* table_array(TomlReader& r, const std::string& key,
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

std::array<double, 3> vec3(TomlReader& r, const toml::node& n, const std::string& key)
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

K number(const std::string& name, double StaticScene::*f, double lo, double hi, bool lo_open,
         const std::string& help, std::optional<std::string> def = std::nullopt)
{
  return {name, "number", io::range_text(lo, hi, lo_open), std::move(def), help,
          [=](TomlReader& r, StaticScene& s) { r.number(name, s.*f, lo, hi, lo_open); },
          [=](const StaticScene& s, io::Settings& m) { m[name] = fmt::format("{}", s.*f); }};
}

std::vector<K> make_static_keys()
{
  const double inf = INFINITY;
  std::vector<K> k;
  k.push_back({"mesh.file", "string", "", "",
               "gmsh .geo/.msh with physical groups (relative to the scene); required",
               [](TomlReader& r, StaticScene& s)
               {
                 r.string("mesh.file", s.mesh_file);
                 if (s.mesh_file.empty())
                   r.fail("mesh.file", "is required");
               },
               {}});
  k.push_back({"mesh.closed", "boolean", "true | false", "false",
               "the surface is closed (checked, oriented outward)",
               [](TomlReader& r, StaticScene& s) { r.boolean("mesh.closed", s.closed); }, {}});
  k.push_back({"mesh.parameters", "table of numbers", "", "",
               "ONELAB numbers of the .geo, e.g. { N = 16 }",
               [](TomlReader& r, StaticScene& s)
               {
                 const toml::node* n = r.find("mesh.parameters");
                 if (!n)
                   return;
                 if (!n->is_table())
                   r.fail("mesh.parameters", "must be a table of numbers");
                 for (const auto& [key, v] : *n->as_table())
                 {
                   auto x = v.value<double>();
                   if (!x)
                     r.fail("mesh.parameters." + std::string(key.str()), "must be a number");
                   s.mesh_parameters[std::string(key.str())] = *x;
                   r.used.insert("mesh.parameters." + std::string(key.str()));
                 }
               },
               {}});
  const std::vector<std::string> tyings{"mitc3", "duran_liberman", "untied"};
  k.push_back({"shell.tying", "string", "mitc3 | duran_liberman | untied", "mitc3",
               "transverse shear: MITC3 tying, Duran-Liberman, or none (locks; for checks)",
               [tyings](TomlReader& r, StaticScene& s)
               {
                 r.string("shell.tying", s.tying);
                 for (const auto& t : tyings)
                   if (s.tying == t)
                     return;
                 r.fail("shell.tying", "= \"" + s.tying
                                           + "\": expected \"mitc3\", \"duran_liberman\" or \"untied\"");
               },
               {}});
  k.push_back(number("shell.thickness", &StaticScene::thickness, 0, inf, true,
                     "wall thickness; required", ""));
  k.push_back(number("shell.E", &StaticScene::E, 0, inf, true, "Young's modulus; required", ""));
  k.push_back(number("shell.nu", &StaticScene::nu, -1, 0.5, true, "Poisson's ratio"));
  k.push_back(number("shell.shear_factor", &StaticScene::shear_factor, 0, inf, true,
                     "transverse shear correction factor kappa", "5/6"));
  {
    // Required: checked after both are read, in the order of the table.
    auto& e = k.back();
    auto read = e.read;
    e.read = [read](TomlReader& r, StaticScene& s)
    {
      read(r, s);
      if (s.thickness <= 0)
        r.fail("shell.thickness", "is required");
      if (s.E <= 0)
        r.fail("shell.E", "is required");
    };
  }
  k.push_back({"loads.area_force", "array of 3 numbers", "", "0, 0, 0",
               "force per unit area [fx, fy, fz]",
               [](TomlReader& r, StaticScene& s)
               {
                 r.vector3("loads.area_force", s.area_force);
                 for (double f : s.area_force)
                   if (!std::isfinite(f))
                     r.fail("loads.area_force", "has a non-finite entry");
               },
               {}});
  k.push_back({"loads.pressure", "number", "", "0", "pressure along the triangle normals",
               [](TomlReader& r, StaticScene& s)
               { r.number("loads.pressure", s.pressure, -INFINITY, INFINITY, false); },
               {}});
  k.push_back({"solver.newton_iterations", "integer", "[1, 100]", "1",
               "1 = linear (small displacement) solution",
               [](TomlReader& r, StaticScene& s)
               { r.integer("solver.newton_iterations", s.newton_iterations, 1, 100); },
               {}});
  k.push_back({"output.dir", "string", "", "out/static", "output directory (--out overrides it)",
               [](TomlReader& r, StaticScene& s) { r.string("output.dir", s.out_dir); }, {}});
  k.push_back({"loads.point", "array of tables", "", "",
               "[[loads.point]] group = \"...\", force = [fx, fy, fz] (at each node of the group)",
               [](TomlReader& r, StaticScene& s)
               {
                 const auto* a = table_array(r, "loads.point", {"group", "force"});
                 for (std::size_t i = 0; a && i < a->size(); ++i)
                 {
                   const auto& t = *(*a)[i].as_table();
                   StaticPointLoad p;
                   p.key = "loads.point[" + std::to_string(i) + "]";
                   auto g = t["group"].value<std::string>();
                   if (!g || !t["force"])
                     r.fail(p.key, "needs group = \"...\" and force = [fx, fy, fz]");
                   p.group = *g;
                   p.force = vec3(r, *t["force"].node(), p.key + ".force");
                   s.point_loads.push_back(p);
                 }
               },
               {}});
  k.push_back({"constraint", "array of tables", "", "",
               "[[constraint]] group = \"...\", fix = [\"ux\", \"uy\", \"uz\", \"rotations\"], "
               "symmetry = \"x\" | \"y\" | \"z\" (plane x = const, etc.); at least one",
               [](TomlReader& r, StaticScene& s)
               {
                 const auto* a = table_array(r, "constraint", {"group", "fix", "symmetry"});
                 for (std::size_t i = 0; a && i < a->size(); ++i)
                 {
                   const auto& t = *(*a)[i].as_table();
                   StaticConstraint c;
                   c.key = "constraint[" + std::to_string(i) + "]";
                   auto g = t["group"].value<std::string>();
                   if (!g)
                     r.fail(c.key, "needs group = \"...\"");
                   c.group = *g;
                   if (t["fix"] && !t["fix"].as_array())
                     r.fail(c.key + ".fix", "must be an array, e.g. fix = [\"uy\"]");
                   if (t["symmetry"] && !t["symmetry"].is_string())
                     r.fail(c.key + ".symmetry", "must be \"x\", \"y\" or \"z\"");
                   if (!t["fix"] && !t["symmetry"])
                     r.fail(c.key, "fixes nothing: give fix = [...] or symmetry = \"x\" | \"y\" | \"z\"");
                   if (const auto* fix = t["fix"].as_array())
                     for (const auto& f : *fix)
                     {
                       auto v = f.value<std::string>();
                       if (v == "ux" || v == "uy" || v == "uz")
                         c.fix_u[(*v)[1] - 'x'] = true;
                       else if (v == "rotations")
                         c.fix_rotations = true;
                       else
                         r.fail(c.key + ".fix", "entries must be \"ux\", \"uy\", \"uz\" or \"rotations\"");
                     }
                   if (auto v = t["symmetry"].value<std::string>())
                   {
                     if (*v != "x" && *v != "y" && *v != "z")
                       r.fail(c.key + ".symmetry", "must be \"x\", \"y\" or \"z\"");
                     c.symmetry_axis = (*v)[0] - 'x';
                   }
                   s.constraints.push_back(c);
                 }
               },
               {}});
  k.push_back({"probe", "array of tables", "", "",
               "[[probe]] name, group (one node), direction = [dx, dy, dz], reference",
               [](TomlReader& r, StaticScene& s)
               {
                 const auto* a = table_array(r, "probe", {"name", "group", "direction", "reference"});
                 for (std::size_t i = 0; a && i < a->size(); ++i)
                 {
                   const auto& t = *(*a)[i].as_table();
                   StaticProbe p;
                   p.key = "probe[" + std::to_string(i) + "]";
                   auto name = t["name"].value<std::string>();
                   auto g = t["group"].value<std::string>();
                   if (!name || !g)
                     r.fail(p.key, "needs name and group");
                   p.name = *name;
                   p.group = *g;
                   if (t["direction"])
                   {
                     p.direction = vec3(r, *t["direction"].node(), p.key + ".direction");
                     if (p.direction[0] == 0 && p.direction[1] == 0 && p.direction[2] == 0)
                       r.fail(p.key + ".direction", "is the zero vector");
                   }
                   if (auto ref = t["reference"].value<double>())
                     p.reference = *ref;
                   s.probes.push_back(p);
                 }
               },
               {}});
  return k;
}

const std::vector<K>& static_keys()
{
  static const std::vector<K> k = make_static_keys();
  return k;
}
} // namespace

StaticScene load_static_scene(const std::string& path, const std::vector<std::string>& overrides)
{
  toml::table root = io::parse_toml_file(path);
  for (const auto& ov : overrides)
    io::apply_override(root, ov);
  StaticScene s;
  s.file = path;
  s.where = path + (overrides.empty() ? "" : " (with --set)");
  TomlReader r{root, s.where, {}};
  io::read_keys(static_keys(), r, s, "capsule static --help");
  return s;
}

std::string static_scene_help()
{
  return io::keys_help(static_keys(), "Static scene keys:");
}

std::string static_scene_markdown() { return io::keys_markdown(static_keys()); }

} // namespace capsule::driver
