#include "io/scene.h"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "flow/flow_factory.h"
#include "io/law_file.h"
#include "io/scene_keys.h"
#include "io/toml_reader.h"
#include "mesh/initial_shape.h"
#include "time/integrator_factory.h"
#include "wall/wall_kinds.h"

namespace capsule::io
{

struct SceneSource
{
  toml::table root; ///< the file with the --set overrides applied
  std::string where; ///< the file as messages name it
};

namespace
{
using K = Key<Scene>;

/// The wall family @p wall is a thin shell (wall_kinds(): it has a thickness); "auto"
/// is not resolved yet, so it is none.
bool is_shell(const std::string& wall)
{
  return wall != "auto" && wall::wall_kind(wall).thickness;
}

/// The shell's own keys (capsule.shell_*) may be given: a shell, or "auto" (which may
/// choose one).
bool shell_keys_apply(const std::string& wall) { return wall == "auto" || is_shell(wall); }

std::string num(double v) { return fmt::format("{}", v); }
std::string opt(const std::optional<double>& v) { return v ? num(*v) : std::string("unset"); }
bool present(const TomlReader& r, const std::string& key)
{
  return r.root.at_path(key).node() != nullptr;
}

/// "a | b | c" for --help.
std::string choices_text(const std::vector<std::string>& c)
{
  std::string out;
  for (const auto& n : c)
    out += (out.empty() ? "" : " | ") + n;
  return out;
}

/// "\"a\", \"b\" or \"c\"" for messages.
std::string expected_text(const std::vector<std::string>& c)
{
  std::string out;
  for (std::size_t i = 0; i < c.size(); ++i)
    out += (i == 0 ? "" : i + 1 == c.size() ? " or " : ", ") + ("\"" + c[i] + "\"");
  return out;
}

/// A key read by @p read and then checked by @p check (against the keys before it).
K then(K k, std::function<void(TomlReader&, Scene&)> check)
{
  auto read = k.read;
  k.read = [read, check](TomlReader& r, Scene& s)
  {
    read(r, s);
    check(r, s);
  };
  return k;
}

/// A key that does not change the numbers (no identity entry; its default is still shown).
K no_setting(K k)
{
  if (!k.default_text && k.settings)
  {
    Settings m;
    k.settings(Scene{}, m);
    k.default_text = m[k.name] == "unset" ? "" : m[k.name];
  }
  k.settings = nullptr;
  return k;
}

K number(const std::string& name, double Scene::*f, double lo, double hi, bool lo_open,
         const std::string& help, std::optional<std::string> def = std::nullopt)
{
  return {name, "number", range_text(lo, hi, lo_open), std::move(def), help,
          [=](TomlReader& r, Scene& s) { r.number(name, s.*f, lo, hi, lo_open); },
          [=](const Scene& s, Settings& m) { m[name] = num(s.*f); }};
}

K optional_number(const std::string& name, std::optional<double> Scene::*f, double lo,
                  double hi, bool lo_open, const std::string& help,
                  std::optional<std::string> def = std::nullopt)
{
  return {name, "number", range_text(lo, hi, lo_open), std::move(def), help,
          [=](TomlReader& r, Scene& s)
          {
            if (!present(r, name))
              return;
            double v = 0;
            r.number(name, v, lo, hi, lo_open);
            s.*f = v;
          },
          [=](const Scene& s, Settings& m) { m[name] = opt(s.*f); }};
}

K integer(const std::string& name, int Scene::*f, int lo, int hi, const std::string& help,
          std::optional<std::string> def = std::nullopt)
{
  return {name, "integer", fmt::format("[{}, {}]", lo, hi), std::move(def), help,
          [=](TomlReader& r, Scene& s) { r.integer(name, s.*f, lo, hi); },
          [=](const Scene& s, Settings& m) { m[name] = std::to_string(s.*f); }};
}

K boolean(const std::string& name, bool Scene::*f, const std::string& help)
{
  return {name, "boolean", "true | false", std::nullopt, help,
          [=](TomlReader& r, Scene& s) { r.boolean(name, s.*f); },
          [=](const Scene& s, Settings& m) { m[name] = s.*f ? "true" : "false"; }};
}

K string(const std::string& name, std::string Scene::*f, const std::string& help)
{
  return {name, "string", "", std::nullopt, help,
          [=](TomlReader& r, Scene& s) { r.string(name, s.*f); },
          [=](const Scene& s, Settings& m) { m[name] = s.*f; }};
}

/// A string that must be one of @p choices.
K choice(const std::string& name, std::string Scene::*f, const std::vector<std::string>& choices,
         const std::string& help, std::optional<std::string> def = std::nullopt)
{
  return {name, "string", choices_text(choices), std::move(def), help,
          [=](TomlReader& r, Scene& s)
          {
            r.string(name, s.*f);
            for (const auto& c : choices)
              if (s.*f == c)
                return;
            r.fail(name, "= \"" + s.*f + "\": expected " + expected_text(choices));
          },
          [=](const Scene& s, Settings& m) { m[name] = s.*f; }};
}

/// The names of a registry's kinds (flows, schemes), in its order.
template <class Kinds>
std::vector<std::string> names_of(const Kinds& kinds)
{
  std::vector<std::string> n;
  for (const auto& k : kinds)
    n.push_back(k.name);
  return n;
}

/// "name: help | name: help" of a registry's kinds, for --help.
template <class Kinds>
std::string help_of(const Kinds& kinds)
{
  std::string h;
  for (const auto& k : kinds)
    h += (h.empty() ? "" : " | ") + k.name + ": " + k.help;
  return h;
}

/// The schemes with error control, as "\"rkc\"" for messages.
std::string error_controlled_schemes()
{
  std::vector<std::string> n;
  for (const auto& k : time::integrator_kinds())
    if (k.error_controlled)
      n.push_back(k.name);
  return expected_text(n);
}

std::vector<K> make_scene_keys()
{
  const double inf = INFINITY;
  std::vector<K> keys;
  // [capsule]
  keys.push_back(string("capsule.mesh", &Scene::mesh,
                        "\"icosphere:N_E\" (N_E = 320, 1280, 5120, 20480, ...), "
                        "\"octasphere:N_E\" (512, 2048, 8192, ...), \"spheroid:R:N_E\" "
                        "(icosphere:N_E made a spheroid of aspect ratio R in [0.2, 5], "
                        "symmetry axis along x, the sphere's volume; R > 1 prolate), "
                        "\"red_cell:N_E\" (icosphere:N_E mapped on the Evans-Fung 1972 "
                        "biconcave red cell, axis along x, the sphere's volume), or a gmsh "
                        ".geo/.msh path relative to the scene"));
  keys.push_back(K{"capsule.orientation", "array of 3 numbers", "non-zero", "[1, 0, 0]",
                   "the direction the mesh's x axis (a spheroid's symmetry axis) is turned "
                   "to at t = 0, e.g. [0, 0, 1] along the vorticity, [1, 1, 0] at 45 degrees "
                   "in the shear plane; the stress-free shape turns with it",
                   [](TomlReader& r, Scene& s)
                   {
                     const toml::node* n = r.find("capsule.orientation");
                     if (!n)
                       return;
                     const toml::array* a = n->as_array();
                     const char* shape = "must be an array of 3 numbers, not all zero, e.g. "
                                         "[0, 0, 1]";
                     if (!a || a->size() != 3)
                       r.fail("capsule.orientation", shape);
                     double nn = 0;
                     for (std::size_t i = 0; i < 3; ++i)
                     {
                       auto v = (*a)[i].value<double>();
                       if (!v || !std::isfinite(*v))
                         r.fail("capsule.orientation", shape);
                       s.orientation[i] = *v;
                       nn += *v * *v;
                     }
                     if (!(nn > 0) || !std::isfinite(nn))
                       r.fail("capsule.orientation", shape);
                   },
                   [](const Scene& s, Settings& m)
                   {
                     m["capsule.orientation"] = num(s.orientation[0]) + "," + num(s.orientation[1])
                                                + "," + num(s.orientation[2]);
                   }});
  keys.push_back(K{"capsule.position", "array of 3 numbers", "finite, |x| <= 1e6", "[0, 0, 0]",
                   "where the centre of the capsule's mesh is put at t = 0, in ell (the "
                   "stress-free shape moves with it): the height over the plane of "
                   "boundary.type = \"plane\", e.g. [0, 2, 0]; in unbounded flow only a "
                   "translation of the results",
                   [](TomlReader& r, Scene& s)
                   {
                     if (!r.find("capsule.position"))
                       return;
                     std::array<double, 3> p{};
                     r.vector3("capsule.position", p);
                     for (double v : p)
                       if (!std::isfinite(v) || std::abs(v) > 1e6)
                         r.fail("capsule.position", "must be 3 finite numbers of at most 1e6 "
                                                    "in magnitude, e.g. [0, 2, 0]");
                     s.position = p;
                   },
                   [](const Scene& s, Settings& m)
                   {
                     // Only when it moves the capsule: earlier runs keep their identity.
                     if (s.position != std::array<double, 3>{0, 0, 0})
                       m["capsule.position"] = num(s.position[0]) + "," + num(s.position[1])
                                               + "," + num(s.position[2]);
                   }});
  keys.push_back(K{"capsule.pair", "array of 3 numbers", "finite, |x| <= 1e6", "",
                   "two identical capsules instead of one (issue 38: capsules in company): "
                   "the vector from the first capsule's centre to the second's, in ell, the "
                   "two centred at capsule.position -/+ pair/2, e.g. [0, 0, 4] side by side "
                   "along the vorticity, [-4, 0.5, 0] to cross in shear; history.csv and "
                   "summary.json report both (D12_2, cx_2, ...). Capsules that overlap at "
                   "the start are refused. Each capsule keeps its own volume (fluid.keep_volume "
                   "on). For now: P1 membranes at flow.viscosity_ratio = 1, a fixed time.t_end",
                   [](TomlReader& r, Scene& s)
                   {
                     if (!r.find("capsule.pair"))
                       return;
                     std::array<double, 3> p{};
                     r.vector3("capsule.pair", p);
                     for (double v : p)
                       if (!std::isfinite(v) || std::abs(v) > 1e6)
                         r.fail("capsule.pair", "must be 3 finite numbers of at most 1e6 in "
                                                "magnitude, e.g. [0, 0, 4]");
                     if (p == std::array<double, 3>{0, 0, 0})
                       r.fail("capsule.pair", "= [0, 0, 0] puts the two capsules on each other");
                     s.pair = p;
                   },
                   [](const Scene& s, Settings& m)
                   {
                     if (s.pair)
                       m["capsule.pair"] = num((*s.pair)[0]) + "," + num((*s.pair)[1]) + ","
                                           + num((*s.pair)[2]);
                   }});
  // Lengths are in units of the radius; far from 1 the areas and moduli overflow.
  keys.push_back(number("capsule.radius", &Scene::radius, 1e-6, 1e6, false,
                        "radius ell of the sphere meshes (the length unit)"));
  keys.push_back(K{"capsule.initial_shape", "string", "", std::nullopt,
                   "the shape at t = 0 when it is not the stress-free one (capsule.mesh, "
                   "where the wall's forms live): \"reference\" | \"sphere\" (the "
                   "mesh's nodes projected on the sphere of its volume) | \"spheroid:R\" "
                   "(the mesh stretched by R^(2/3) along capsule.orientation and R^(-1/3) "
                   "across, the same volume; R in [0.2, 5]) | \"red_cell\" (the Evans-Fung "
                   "biconcave cell of the mesh's volume, axis along capsule.orientation; on a "
                   "red_cell:N_E mesh, the mesh itself) | "
                   "a gmsh .geo/.msh path with "
                   "the mesh's nodes and triangles in the same order at other positions. "
                   "The capsule keeps the initial volume. A start that stretches a triangle by more "
                   "than 5 or compresses it below 0.05, or folds the surface, is refused",
                   [](TomlReader& r, Scene& s) { r.string("capsule.initial_shape", s.initial_shape); },
                   [](const Scene& s, Settings& m)
                   {
                     m["capsule.initial_shape"] =
                         s.initial_shape.empty() ? "reference" : s.initial_shape;
                   }});
  keys.push_back(number("capsule.inflation", &Scene::inflation, 1, 1.5, false,
                        "inflation prestress (Lac & Barthes-Biesel 2005): the run starts from "
                        "the initial shape scaled by this stretch about its centroid, the "
                        "stress-free shape stays capsule.mesh (radius ell: Ca_s uses the "
                        "stress-free radius; the inflated sphere has radius inflation * ell "
                        "and an isotropic tension at rest)"));
  keys.push_back(then(
      choice("capsule.initial_size", &Scene::initial_size, {"volume", "area"},
             "what a mapped capsule.initial_shape (\"sphere\", \"spheroid:R\", "
             "\"red_cell\") keeps of the stress-free mesh, on the flat facets: volume "
             "(the shape scaled to the mesh's volume) | area (to the mesh's area: a red "
             "cell whose stress-free "
             "cytoskeleton is a spheroid of the same area and a larger volume; the length "
             "unit stays capsule.radius, the stress-free mesh's)",
             "volume"),
      [](TomlReader& r, Scene& s)
      {
        if (s.initial_size == "area"
            && (mesh::is_reference_shape(s.initial_shape) || !mesh::is_mapped_shape(s.initial_shape)))
          r.fail("capsule.initial_size",
                 "= \"area\" scales a mapped capsule.initial_shape (\"sphere\", "
                 "\"spheroid:R\" or \"red_cell\"); capsule.initial_shape is \""
                     + (s.initial_shape.empty() ? std::string("reference") : s.initial_shape)
                     + "\"");
      }));
  std::vector<std::string> walls = names_of(wall::wall_kinds());
  walls.push_back("auto");
  keys.push_back(choice("capsule.wall", &Scene::wall, walls,
                        help_of(wall::wall_kinds()) + " | auto: the shell when "
                        "goal.quantity is the wrinkles, when Ca_s is below the law's measured "
                        "buckling limit, or when bending changes D12 by more than "
                        "goal.tolerance/3 (measured relation, docs/plan.md); else the Hooke "
                        "membrane"));
  keys.push_back(then(choice("capsule.element", &Scene::element, {"p1", "p2"},
                             "p1: flat 3-node triangles, P1 load | p2: curved 6-node triangles "
                             "(mid-edge nodes on the sphere or, for a .geo, on gmsh's surface), "
                             "P2 load and P2 Stokeslet; membrane wall only; docs/accuracy.md"),
                      [](TomlReader& r, Scene& s)
                      {
                        if (s.element != "p2")
                          return;
                        if (s.wall == "auto")
                          r.fail("capsule.element",
                                 "= \"p2\" with capsule.wall = \"auto\": the P2 shell is not "
                                 "done; choose capsule.wall = \"membrane\"");
                        if (!wall::wall_kind(s.wall).p2)
                          r.fail("capsule.element", "= \"p2\" is available for the membrane "
                                                    "wall only (the P2 shell is not done; "
                                                    "docs/accuracy.md)");
                      }));
  keys.push_back(then(optional_number("capsule.thickness", &Scene::thickness, 0, 0.5, true,
                                      "alpha = wall thickness / ell (needed by the shell and "
                                      "by flow.Ca_v)"),
                      [](TomlReader& r, Scene& s)
                      {
                        if (s.wall != "auto" && wall::wall_kind(s.wall).thickness && !s.thickness)
                          r.fail("capsule.wall", "= \"shell\" needs 'capsule.thickness' "
                                                 "(alpha = thickness / ell)");
                      }));
  keys.push_back(then(string("capsule.law", &Scene::law,
                             "membrane law: a name of 'capsule laws' (forms/laws/), or a law "
                             "file \"path/my_law.py\" (relative to the scene) compiled when "
                             "the run starts (docs/laws.md)"),
                      [](TomlReader& r, Scene& s)
                      {
                        if (!present(r, "capsule.law") || s.law == "hooke")
                          return;
                        if (names_law_file(s.law))
                        {
                          try
                          {
                            s.law_path = resolve_law_file(s.law, s.base_dir);
                          }
                          catch (const std::invalid_argument& e)
                          {
                            r.fail("capsule.law", std::string("= \"") + s.law + "\": " + e.what());
                          }
                        }
                        if (s.wall == "auto")
                          r.fail("capsule.law",
                                 "= \"" + s.law + "\" with capsule.wall = \"auto\": auto chooses "
                                 "between the Hooke membrane and the shell (a generalized Hooke "
                                 "material); set capsule.wall = \"membrane\" for another law");
                        if (s.wall != "auto" && !wall::wall_kind(s.wall).membrane_law)
                          r.fail("capsule.law", "= \"" + s.law + "\" applies to the membrane "
                                 "wall; the shell wall is the generalized Hooke material of "
                                 "forms/shell/shell_kinematics.py");
                      }));
  keys.push_back(K{"capsule.law_parameters", "table of numbers", "", "",
                   "the law's constants, e.g. { C = 1.0 } (see 'capsule laws')",
                   [](TomlReader& r, Scene& s)
                   {
                     const toml::node* n = r.root.at_path("capsule.law_parameters").node();
                     if (!n)
                       return;
                     if (!n->is_table())
                       r.fail("capsule.law_parameters", "must be a table of numbers, e.g. { C = 1.0 }");
                     for (const auto& [k, v] : *n->as_table())
                     {
                       std::string key = "capsule.law_parameters." + std::string(k.str());
                       if (!v.is_number())
                         r.fail(key, "must be a number");
                       s.law_parameters[std::string(k.str())] = *v.value<double>();
                       r.used.insert(key);
                     }
                     if (s.wall != "auto" && !wall::wall_kind(s.wall).membrane_law)
                       r.fail("capsule.law_parameters", "applies to the membrane wall only");
                   },
                   [](const Scene& s, Settings& m)
                   {
                     for (const auto& [k, v] : s.law_parameters)
                       m["capsule.law_parameters." + k] = num(v);
                   }});
  keys.push_back(then(optional_number("capsule.bending_modulus", &Scene::bending_modulus, 0, 100,
                                      true,
                                      "E_b = kappa / (G_s ell^2): a Helfrich bending energy "
                                      "(kappa/2) int (2H - c0)^2 dA added to the membrane law "
                                      "(Juelicher's discretization, docs/bending.md; red cells: "
                                      "E_b ~ 0.005-0.03); membrane wall only (the shell bends by "
                                      "its thickness: E_b = alpha^2/3)"),
                      [](TomlReader& r, Scene& s)
                      {
                        if (s.bending_modulus
                            && (s.wall == "auto" || !wall::wall_kind(s.wall).membrane_law))
                          r.fail("capsule.bending_modulus",
                                 "applies to capsule.wall = \"membrane\" (the shell bends by "
                                 "its thickness, K_b of Eq. 18: E_b = alpha^2/3)");
                      }));
  keys.push_back(then(number("capsule.spontaneous_curvature", &Scene::spontaneous_curvature, -10,
                             10, false,
                             "c0 ell, the spontaneous curvature of the Helfrich energy (0: the "
                             "sphere is its stationary shape; positive bends like the outward "
                             "sphere); needs capsule.bending_modulus"),
                      [](TomlReader& r, Scene& s)
                      {
                        if (present(r, "capsule.spontaneous_curvature") && !s.bending_modulus)
                          r.fail("capsule.spontaneous_curvature",
                                 "needs capsule.bending_modulus (the Helfrich energy it belongs "
                                 "to)");
                      }));
  const std::vector<std::string> tyings{"mitc3", "duran_liberman"};
  keys.push_back(K{"capsule.shell_tying", "string", choices_text(tyings), "mitc3",
                   "shell transverse-shear element: mitc3 (P1 directors, tying at edge "
                   "midpoints) | duran_liberman (P2 directors, edge-moment tying; ~4x the "
                   "rotation unknowns, locking free; docs/wrinkles.md); capsule.wall = shell "
                   "or auto only",
                   [tyings](TomlReader& r, Scene& s)
                   {
                     if (!shell_keys_apply(s.wall))
                     {
                       if (present(r, "capsule.shell_tying"))
                         r.fail("capsule.shell_tying", "applies to capsule.wall = \"shell\" only");
                       return;
                     }
                     r.string("capsule.shell_tying", s.shell_tying);
                     if (s.shell_tying != tyings[0] && s.shell_tying != tyings[1])
                       r.fail("capsule.shell_tying", "= \"" + s.shell_tying + "\": expected "
                                                         + expected_text(tyings));
                   },
                   [](const Scene& s, Settings& m)
                   { m["capsule.shell_tying"] = is_shell(s.wall) ? s.shell_tying : "unset"; }});
  keys.push_back(K{"capsule.shell_newton_rtol", "number", range_text(1e-14, 1e-1, false),
                   "1e-05",
                   "the shell's Newton (Eq. 24b) stops at |r| <= rtol |r_0|; capsule.wall = "
                   "shell or auto only",
                   [](TomlReader& r, Scene& s)
                   {
                     if (!shell_keys_apply(s.wall))
                     {
                       if (present(r, "capsule.shell_newton_rtol"))
                         r.fail("capsule.shell_newton_rtol",
                                "applies to capsule.wall = \"shell\" only");
                       return;
                     }
                     r.number("capsule.shell_newton_rtol", s.shell_newton_rtol, 1e-14, 1e-1, false);
                   },
                   [](const Scene& s, Settings& m)
                   {
                     m["capsule.shell_newton_rtol"]
                         = is_shell(s.wall) ? num(s.shell_newton_rtol) : std::string("unset");
                   }});
  const std::vector<std::string> layouts{"replicated", "distributed"};
  keys.push_back(K{"capsule.shell_layout", "string", choices_text(layouts), "replicated",
                   "the shell under mpirun: replicated (every rank solves the whole wall: bit "
                   "for bit the serial run, resume included) | distributed (mitc3 only: the "
                   "wall mesh partitioned over the ranks, the director system factored by "
                   "parallel MUMPS, which is not bit-reproducible: runs agree with the serial "
                   "one to rounding); one rank: the same; capsule.wall = shell or auto only; "
                   "docs/shell_mpi.md",
                   [layouts](TomlReader& r, Scene& s)
                   {
                     if (!shell_keys_apply(s.wall))
                     {
                       if (present(r, "capsule.shell_layout"))
                         r.fail("capsule.shell_layout", "applies to capsule.wall = \"shell\" only");
                       return;
                     }
                     r.string("capsule.shell_layout", s.shell_layout);
                     if (s.shell_layout != layouts[0] && s.shell_layout != layouts[1])
                       r.fail("capsule.shell_layout", "= \"" + s.shell_layout + "\": expected "
                                                          + expected_text(layouts));
                     if (s.shell_tying == "duran_liberman" && s.shell_layout == "distributed")
                       r.fail("capsule.shell_layout",
                              "= \"distributed\" is built for capsule.shell_tying = \"mitc3\" "
                              "only (use \"replicated\" with duran_liberman)");
                   },
                   [](const Scene& s, Settings& m)
                   { m["capsule.shell_layout"] = is_shell(s.wall) ? s.shell_layout : "unset"; }});

  // [flow]
  keys.push_back(choice("flow.type", &Scene::flow_type, names_of(flow::flow_kinds()), help_of(flow::flow_kinds())));
  keys.push_back(K{"flow.gradient", "3x3 array of numbers", "traceless", "",
                   "L for flow.type = \"linear\", row major, in units of the rate, e.g. "
                   "[[0, 1, 0], [0, 0, 0], [0, 0, 0]] (= shear)",
                   [](TomlReader& r, Scene& s)
                   {
                     const toml::node* n = r.find("flow.gradient");
                     if (!n)
                     {
                       if (s.flow_type == "linear")
                         r.fail("flow.type", "= \"linear\" needs 'flow.gradient' (3x3, traceless)");
                       return;
                     }
                     if (s.flow_type != "linear")
                       r.fail("flow.gradient", "is only used with flow.type = \"linear\"");
                     const toml::array* rows = n->as_array();
                     const char* shape = "must be a 3x3 array of numbers, e.g. [[0, 1, 0], "
                                         "[0, 0, 0], [0, 0, 0]]";
                     if (!rows || rows->size() != 3)
                       r.fail("flow.gradient", shape);
                     double mx = 0;
                     for (std::size_t i = 0; i < 3; ++i)
                     {
                       const toml::array* row = (*rows)[i].as_array();
                       if (!row || row->size() != 3)
                         r.fail("flow.gradient", shape);
                       for (std::size_t j = 0; j < 3; ++j)
                       {
                         auto v = (*row)[j].value<double>();
                         if (!v || !std::isfinite(*v))
                           r.fail("flow.gradient", shape);
                         s.gradient[3 * i + j] = *v;
                         mx = std::max(mx, std::abs(*v));
                       }
                     }
                     const double tr = s.gradient[0] + s.gradient[4] + s.gradient[8];
                     if (mx == 0)
                       r.fail("flow.gradient", "is zero: no flow");
                     if (std::abs(tr) > 1e-12 * mx)
                       r.fail("flow.gradient", "has trace " + std::to_string(tr)
                                                   + ": an incompressible flow needs a "
                                                     "traceless gradient");
                   },
                   [](const Scene& s, Settings& m)
                   {
                     std::string g;
                     for (double v : s.gradient)
                     {
                       if (!g.empty())
                         g += ',';
                       g += num(v);
                     }
                     m["flow.gradient"] = g;
                   }});
  keys.push_back(number("flow.Ca_s", &Scene::Ca_s, 1e-6, 1e3, false,
                        "surface capillary number mu rate ell / G_s (Eq. 17) with the rate "
                        "of flow.type; times are in 1/rate"));
  keys.push_back(then(optional_number("flow.Ca_v", &Scene::Ca_v, 1e-9, 1e3, false,
                                      "bulk capillary number mu rate / G (Eq. 16), instead of "
                                      "Ca_s: Ca_s = Ca_v / alpha (Eq. 17)"),
                      [](TomlReader& r, Scene& s)
                      {
                        if (!s.Ca_v)
                          return;
                        if (present(r, "flow.Ca_s"))
                          r.fail("flow.Ca_v", "and 'flow.Ca_s' are both given; give one "
                                              "(Ca_s = Ca_v / alpha, Eq. 17)");
                        if (!s.thickness)
                          r.fail("flow.Ca_v", "needs 'capsule.thickness' (alpha) to define "
                                              "Ca_s = Ca_v / alpha");
                      }));

  keys.push_back(K{"flow.viscosity_ratio", "number", "[0.05, 20]", std::nullopt,
                   "lambda = inner / outer viscosity; 1: Eq. 14 as it stands, otherwise the "
                   "double-layer boundary integral solved by GMRES at every evaluation (P1 and "
                   "P2; docs/viscosity_contrast.md)",
                   [](TomlReader& r, Scene& s)
                   {
                     r.number("flow.viscosity_ratio", s.viscosity_ratio, 0, INFINITY, true);
                     if (s.viscosity_ratio == 1)
                       return;
                     if (s.viscosity_ratio < 0.05 || s.viscosity_ratio > 20)
                       r.fail("flow.viscosity_ratio",
                              fmt::format("= {} is outside the working range [0.05, 20]: the "
                                          "double-layer equation's condition number grows as "
                                          "1/lambda and lambda beyond it (the volume and "
                                          "rigid-body modes), and GMRES without their deflation "
                                          "is not validated there",
                                          s.viscosity_ratio));
                   },
                   [](const Scene& s, Settings& m)
                   { m["flow.viscosity_ratio"] = num(s.viscosity_ratio); }});
  // [goal] (issue 11): the quantity and relative tolerance the run is for, and when.
  const std::vector<std::string> quantities{"D12", "theta_over_pi", "L1", "L2", "L3",
                                            "wrinkle_wavelength"};
  keys.push_back(K{"goal.quantity", "string", choices_text(quantities), "D12",
                   "what the run is for (used by capsule.wall = \"auto\" and by the plan)",
                   [quantities](TomlReader& r, Scene& s)
                   {
                     const toml::node* g = r.root.at_path("goal").node();
                     if (!g)
                       return;
                     if (!g->is_table())
                       r.fail("goal", "must be a table: [goal] quantity = \"D12\", tolerance = "
                                      "1e-3, at = \"steady\"");
                     s.goal_given = true;
                     r.string("goal.quantity", s.goal_quantity);
                     for (const auto& q : quantities)
                       if (q == s.goal_quantity)
                         return;
                     r.fail("goal.quantity", "= \"" + s.goal_quantity + "\": expected "
                                                 + expected_text(quantities));
                   },
                   [](const Scene& s, Settings& m)
                   { m["goal.quantity"] = s.goal_given ? s.goal_quantity : std::string("unset"); }});
  keys.push_back(K{"goal.tolerance", "number", range_text(1e-6, 0.5, false), "0.01",
                   "relative error wanted in goal.quantity",
                   [](TomlReader& r, Scene& s)
                   {
                     if (s.goal_given)
                       r.number("goal.tolerance", s.goal_tolerance, 1e-6, 0.5, false);
                   },
                   [](const Scene& s, Settings& m)
                   {
                     m["goal.tolerance"] = s.goal_given ? num(s.goal_tolerance) : std::string("unset");
                   }});
  keys.push_back(K{"goal.plan", "boolean", "true | false", "true",
                   "with a [goal], capsule run first runs capsule plan (pilot runs on coarse "
                   "meshes, ~1 min) and runs the setting it picks; capsule.mesh, "
                   "capsule.element, time.scheme/tolerance/dt given by you are kept; false: "
                   "the mesh and scheme are yours",
                   [](TomlReader& r, Scene& s)
                   {
                     if (s.goal_given)
                       r.boolean("goal.plan", s.goal_plan);
                   },
                   [](const Scene& s, Settings& m)
                   { m["goal.plan"] = s.goal_given && s.goal_plan ? "true" : "false"; }});
  keys.push_back(K{"goal.safety", "number", range_text(0.01, 1, false), std::nullopt,
                   "the plan picks the cheapest setting predicted within goal.safety x "
                   "goal.tolerance",
                   [](TomlReader& r, Scene& s)
                   {
                     if (s.goal_given)
                       r.number("goal.safety", s.goal_safety, 0.01, 1.0, false);
                   },
                   [](const Scene& s, Settings& m) { m["goal.safety"] = num(s.goal_safety); }});
  keys.push_back(K{"goal.at", "\"steady\" or number", "\"steady\" | (0, 1e6]", "",
                   "\"steady\" (= time.t_end = \"steady\") or a time (= time.t_end)",
                   [](TomlReader& r, Scene& s)
                   {
                     const toml::node* at = s.goal_given ? r.root.at_path("goal.at").node() : nullptr;
                     if (!at)
                       return;
                     r.used.insert("goal.at");
                     if (at->is_string() && *at->value<std::string>() == "steady")
                       s.until_steady = true;
                     else if (at->is_number())
                     {
                       const double t = *at->value<double>();
                       if (!(t > 0 && t <= 1e6))
                         r.fail("goal.at", "must be \"steady\" or a time in (0, 1e6]");
                       if (present(r, "time.t_end"))
                         r.fail("goal.at", "and time.t_end are both given; give one");
                       s.t_end = t;
                     }
                     else
                       r.fail("goal.at", "must be \"steady\" or a time (a number)");
                   },
                   [](const Scene& s, Settings& m)
                   { m["goal.until_steady"] = s.until_steady ? "true" : "false"; }});

  // [time]
  keys.push_back(number("time.t_max", &Scene::t_max, 1e-6, 1e6, false,
                        "bound of a run until steady"));
  keys.push_back(K{"time.t_end", "number or \"steady\"", "[1e-6, 1e6] | \"steady\"",
                   std::nullopt,
                   "end time, in 1/rate, or \"steady\": until steady (stop.steady_tolerance, "
                   "default goal.tolerance/10), at most time.t_max",
                   [](TomlReader& r, Scene& s)
                   {
                     const toml::node* te = r.root.at_path("time.t_end").node();
                     if (te && te->is_string())
                     {
                       r.used.insert("time.t_end");
                       if (*te->value<std::string>() != "steady")
                         r.fail("time.t_end", "= \"" + *te->value<std::string>()
                                                  + "\": expected a time (a number) or \"steady\"");
                       s.until_steady = true;
                     }
                     else
                       r.number("time.t_end", s.t_end, 1e-6, 1e6, false);
                     if (s.until_steady)
                     {
                       // Until steady: stop.steady_tolerance (default a tenth of the goal's
                       // tolerance, so that the settling error stays well inside it),
                       // bounded by time.t_max.
                       if (!te || te->is_string())
                         s.t_end = s.t_max;
                       if (!present(r, "stop.steady_tolerance"))
                         s.steady_tolerance = s.goal_tolerance / 10;
                     }
                   },
                   [](const Scene& s, Settings& m) { m["time.t_end"] = num(s.t_end); }});
  keys.push_back(number("time.max_steps", &Scene::max_steps, 1, 1e12, false,
                        "refuse runs of more time steps than this"));
  keys.push_back(K{"time.dt", "number", "(0, time.t_end]", "",
                   "time step; unset: euler/heun take half the measured Eq. 19 bound, 0.5 * "
                   "0.36 dx Ca_s / (ell (1 + Ca_s)), or less if the wall's estimated spectral "
                   "radius rho asks for it (stiff laws); rkc, ros2 and ros34pw2 choose dt by error control. "
                   "Given: fixed (rkc: stages from rho)",
                   [](TomlReader& r, Scene& s)
                   {
                     if (!present(r, "time.dt"))
                       return;
                     double dt = 0;
                     r.number("time.dt", dt, 0, s.t_end, true);
                     if (s.t_end / dt > s.max_steps)
                     {
                       std::ostringstream m;
                       m << "= " << dt << " makes " << s.t_end / dt << " steps to t_end = "
                         << s.t_end << ", more than time.max_steps = " << s.max_steps
                         << " (raise it if you mean it)";
                       r.fail("time.dt", m.str());
                     }
                     s.dt = dt;
                   },
                   [](const Scene& s, Settings& m) { m["time.dt"] = opt(s.dt); }});
  keys.push_back(choice("time.scheme", &Scene::scheme, names_of(time::integrator_kinds()),
                        help_of(time::integrator_kinds())));
  keys.push_back(K{"time.tolerance", "number", range_text(1e-8, 1e6, false),
                   "from the mesh: 1e-2, 3e-3, 1e-3, ... 1e-6, the largest whose measured time "
                   "error is below a third of the mesh's estimated discretization error "
                   "(icosphere:1280 3e-3, 5120 1e-3; p2 icosphere:320 3e-4, 1280 1e-5)",
                   "error-controlled schemes (rkc, ros2, ros34pw2): allowed local error in any "
                   "node position per unit time (in ell; ~ global error at t = 1; ros2 holds "
                   "its first-order estimate, ~ h^2, below it per step); summary.json tolerance, "
                   "tolerance_source",
                   [](TomlReader& r, Scene& s)
                   {
                     if (present(r, "time.tolerance") && !time::integrator_kind(s.scheme).error_controlled)
                       r.fail("time.tolerance", "is used by time.scheme = " + error_controlled_schemes()
                                                    + " only (the other schemes take a fixed time.dt)");
                     if (present(r, "time.tolerance") && s.dt)
                       r.fail("time.tolerance", "and 'time.dt' are both given: a fixed dt has "
                                                "no error control");
                     // Below 1e-8 ell per unit time the steps approach round-off.
                     r.number("time.tolerance", s.tolerance, 1e-8, 1e6, false);
                   },
                   [](const Scene& s, Settings& m)
                   {
                     // Unset: the run resolves it from the mesh (driver/tolerance_choice.h),
                     // so a checkpoint of an unset tolerance is not one of a given 1e-4.
                     m["time.tolerance"] = s.given.count("time.tolerance")
                                               ? num(s.tolerance)
                                               : std::string("unset");
                   }});
  {
    K k = choice("time.preconditioner", &Scene::preconditioner, {"local", "none"},
                 "ros2, ros34pw2: the preconditioner of their Krylov solves, \"local\" (the membrane's "
                 "assembled tangent times each node's self-mobility, factored; P1 only; a "
                 "shell uses the Hooke membrane of its in-plane modulus) or \"none\"; summary.json "
                 "preconditioner, SCHEME_krylov_per_solve_mean");
    auto read = k.read;
    k.read = [read](TomlReader& r, Scene& s)
    {
      if (present(r, "time.preconditioner") && !time::integrator_kind(s.scheme).linearly_implicit)
        r.fail("time.preconditioner", "is used by the linearly implicit time.scheme = "
                                      "\"ros2\" | \"ros34pw2\" only");
      read(r, s);
    };
    keys.push_back(k);
  }
  {
    // Read only by the linearly implicit schemes: refused elsewhere, as time.preconditioner.
    auto implicit_only = [](K k)
    {
      auto read = k.read;
      const std::string name = k.name;
      k.read = [read, name](TomlReader& r, Scene& s)
      {
        if (present(r, name) && !time::integrator_kind(s.scheme).linearly_implicit)
          r.fail(name, "is used by the linearly implicit time.scheme = \"ros2\" | "
                       "\"ros34pw2\" only");
        read(r, s);
      };
      return k;
    };
    keys.push_back(implicit_only(choice(
        "time.jacobian_fluid", &Scene::jacobian_fluid, {"operator", "kernel"},
        "ros2, ros34pw2: how J applies the single layer, \"operator\" (built once at the "
        "linearized positions, near corrections stored as sparse blocks, the vertex far rule "
        "on P1, the run's on P2; rebuilt after time.jacobian_refresh) or \"kernel\" (the run's "
        "quadrature in full at every Krylov iteration); summary.json jacobian_operator_builds")));
    keys.push_back(implicit_only(number(
        "time.jacobian_refresh", &Scene::jacobian_refresh, 0, 1, false,
        "ros2, ros34pw2 with time.jacobian_fluid = \"operator\": rebuild J's single layer (and "
        "the preconditioner) once a vertex edge vector has changed by this fraction of its "
        "length since the last build, by strain or rotation (0: every step)")));
  }
  keys.push_back(integer("time.spectral_refresh", &Scene::spectral_refresh, 1, 1000000,
                         "rkc: steps between spectral radius estimates"));
  keys.push_back(integer("time.max_stages", &Scene::max_stages, 2, 1000, "rkc: largest stage count"));
  {
    // time.stages is checked before it is read: its meaning needs the scheme and dt.
    K k = integer("time.stages", &Scene::stages, 2, 1000,
                  "rkc with time.dt: a fixed stage count (stability maps); unset: from rho", "");
    auto read = k.read;
    k.read = [read](TomlReader& r, Scene& s)
    {
      if (!present(r, "time.stages"))
        return;
      if (!time::integrator_kind(s.scheme).stabilized || !s.dt)
        r.fail("time.stages", "fixes the stage count of time.scheme = \"rkc\" and needs a fixed "
                              "time.dt (stability studies); leave it unset otherwise");
      read(r, s);
    };
    keys.push_back(k);
  }

  // [fluid]
  keys.push_back(K{"fluid.near_factor", "number", range_text(0.5, 100, false), "2; p2: 1.5",
                   "accurate quadrature within this many element diameters of the target",
                   [](TomlReader& r, Scene& s)
                   {
                     // Six-node triangles: splitting until 1.5 piece diameters is as
                     // accurate as 2 and 1.65x cheaper (bench/stokeslet_p1_p2: 6.1e-6 vs
                     // 6.1e-6 on P2 icosphere:1280; 1.0 doubles the error).
                     if (s.element == "p2")
                       s.near_factor = 1.5;
                     r.number("fluid.near_factor", s.near_factor, 0.5, 100, false);
                   },
                   [](const Scene& s, Settings& m) { m["fluid.near_factor"] = num(s.near_factor); }});
  keys.push_back(integer("fluid.singular_points", &Scene::singular_points, 1, 64,
                         "Gauss points on elements touching the target"));
  const std::vector<std::string> rules{"vertex", "centroid", "dunavant3", "dunavant6", "dunavant7"};
  {
    K k = choice("fluid.far_rule", &Scene::far_rule, rules,
                 "cheap rule beyond the correction radius (docs/speed.md); vertex and centroid "
                 "are degree-1, speed-only rules: first order at best, 4e-3 error at 1280; not "
                 "for results",
                 "dunavant3; p2: dunavant6");
    auto read = k.read;
    k.read = [read](TomlReader& r, Scene& s)
    {
      // Six-node triangles: Dunavant's 6 points (degree 4, the P2 load times the curved
      // area element) unless the scene says otherwise (bench/stokeslet_p1_p2).
      if (s.element == "p2")
        s.far_rule = "dunavant6";
      read(r, s);
      if (s.viscosity_ratio != 1 && s.far_rule == "vertex")
        r.fail("fluid.far_rule", "= \"vertex\" has no double-layer counterpart (flow.viscosity_ratio "
                                 "!= 1): use centroid, dunavant3, dunavant6 or dunavant7");
      if (s.element == "p2" && s.far_rule == "vertex")
        r.fail("fluid.far_rule", "= \"vertex\" has no six-node counterpart (the P2 vertex "
                                 "weights int N_k dS vanish): use dunavant6 or dunavant7");
    };
    keys.push_back(k);
  }
  keys.push_back(number("fluid.correction_factor", &Scene::correction_factor, 1, 100, false,
                        "accurate rule within this many element diameters of the target, "
                        "fluid.far_rule beyond"));
  keys.push_back(optional_number("fluid.correction_blend", &Scene::correction_blend, 0, 2, false,
                                 "the accurate rule fades into the far rule (a C2 step) from "
                                 "fluid.correction_factor to (1 + this) times it, so the "
                                 "velocity has no jump where an element crosses that radius "
                                 "(single and double layer); 0: a hard switch at "
                                 "fluid.correction_factor. Unset: 0.1 for an error-controlled "
                                 "time.scheme without time.dt (its step control sees the "
                                 "switch's jumps at strong loads: step-size underflow, "
                                 "docs/prestress.md; ~4 % per evaluation), else 0"));
  keys.push_back(boolean("fluid.keep_volume", &Scene::keep_volume,
                         "remove the discrete volume flux of every velocity (a rank-one "
                         "correction of the size of the discretization error): for long runs "
                         "on stretched meshes, whose single layer leaks volume; always on for "
                         "flow.viscosity_ratio != 1, for starts away from the stress-free "
                         "shape and for capsule.pair (each capsule its own)"));
  keys.push_back(choice("fluid.far_field", &Scene::far_field, {"auto", "direct", "treecode"},
                        "how the far rule is summed over all source points: direct (every "
                        "pair, O(N^2)) or the barycentric Lagrange treecode (O(N log N), "
                        "docs/far_field.md); auto: the treecode from 1e8 target-source pairs "
                        "(P1 icosphere:20480, P2 icosphere:5120 and finer)"));
  keys.push_back(K{"fluid.treecode_degree", "integer", "[1, 12]", std::nullopt,
                   "treecode interpolation degree per dimension ((n+1)^3 proxies a cluster); "
                   "unset: the smallest degree whose measured error is at most a tenth of the "
                   "mesh's estimated discretization error",
                   [](TomlReader& r, Scene& s)
                   {
                     if (!present(r, "fluid.treecode_degree"))
                       return;
                     int v = 0;
                     r.integer("fluid.treecode_degree", v, 1, 12);
                     s.treecode_degree = v;
                   },
                   [](const Scene& s, Settings& m)
                   {
                     m["fluid.treecode_degree"] = s.treecode_degree
                                                      ? std::to_string(*s.treecode_degree)
                                                      : std::string("unset");
                   }});
  keys.push_back(number("fluid.treecode_theta", &Scene::treecode_theta, 0.2, 0.9, false,
                        "treecode separation: a cluster acts through its proxies on a batch "
                        "when (r_batch + r_cluster) < theta x their distance"));

  // [boundary]
  {
    K k{"boundary.type", "string", "none | plane", "none",
        "none: the capsule in unbounded fluid | plane: a no-slip plane wall y = 0 with the "
        "fluid on y > 0, by Blake's (1971) image system in the single layer (exact for a "
        "plane; no wall mesh; docs/plane_wall.md). Put the capsule over it with "
        "capsule.position; flow.type shear (u = rate y, zero on the wall) or rest, or a "
        "linear flow.gradient that vanishes on y = 0. For now: P1 elements and "
        "flow.viscosity_ratio = 1",
        [](TomlReader& r, Scene& s)
        {
          if (s.pair)
          {
            // capsule.pair against the keys read after it (checked here, the last of them).
            auto refuse = [&](const std::string& why) { r.fail("capsule.pair", why); };
            if (s.element != "p1")
              refuse("is for P1 elements for now: use capsule.element = \"p1\"");
            if (s.wall == "shell")
              refuse("is for membrane walls for now: use capsule.wall = \"membrane\"");
            if (s.viscosity_ratio != 1)
              refuse("has no contrast solve over two surfaces yet: flow.viscosity_ratio must be 1");
            if (s.inflation != 1 || !s.initial_shape.empty())
              refuse("starts both capsules stress-free for now: leave capsule.inflation and "
                     "capsule.initial_shape unset");
            if (s.until_steady || s.goal_given)
              refuse("runs to a fixed time.t_end (the steady stop and the planner judge one capsule)");
          }
          r.string("boundary.type", s.boundary);
          if (s.boundary != "none" && s.boundary != "plane")
            r.fail("boundary.type", "= \"" + s.boundary + "\" is not one of: none, plane");
          if (s.boundary == "none")
            return;
          auto refuse = [&](const std::string& why) { r.fail("boundary.type", "= \"plane\" " + why); };
          if (s.goal_given)
            refuse("is not in capsule plan's model (its pilots are one capsule in unbounded flow, "
                   "on P1 and P2 meshes): remove the [goal] and choose the mesh and scheme");
          if (s.element != "p1")
            refuse("has no six-node image quadrature yet: use capsule.element = \"p1\"");
          if (s.viscosity_ratio != 1)
            refuse("has no double-layer image yet: flow.viscosity_ratio must be 1");
          if (s.flow_type == "planar_extension")
            refuse("needs an undisturbed flow that vanishes on the wall y = 0: planar "
                   "extension does not (use shear, rest or a linear flow.gradient)");
          if (s.flow_type == "linear")
            for (int i = 0; i < 3; ++i)
              if (s.gradient[3 * i] != 0 || s.gradient[3 * i + 2] != 0)
                refuse("needs an undisturbed flow that vanishes on the wall y = 0: "
                       "flow.gradient must have zero first and third columns (u = L x "
                       "depends on y only)");
          if (!(s.position[1] > 0))
            refuse("needs the capsule above the wall: capsule.position[1] must be its "
                   "centre's height over y = 0, e.g. [0, 2, 0]");
        },
        [](const Scene& s, Settings& m)
        {
          if (s.boundary != "none")
            m["boundary.type"] = s.boundary;
        }};
    keys.push_back(k);
  }

  // [contact] (in a run's identity only when on: every earlier run keeps its identity)
  auto when_contact = [](K k)
  {
    auto settings = k.settings;
    k.settings = [settings](const Scene& s, Settings& m)
    {
      if (s.contact_range)
        settings(s, m);
    };
    return k;
  };
  keys.push_back(when_contact(then(optional_number("contact.range", &Scene::contact_range, 0.005, 1, false,
                                      "a short-range repulsion between the capsules of "
                                      "capsule.pair, and between a capsule and the plane of "
                                      "boundary.type, within this distance in ell: the traction "
                                      "contact.strength (1 - d/range)^2 (pairs of nodes: equal "
                                      "and opposite forces, so no net force). Stokes flow keeps "
                                      "surfaces apart by lubrication alone, which a mesh "
                                      "resolves only down to gaps of about one element "
                                      "(docs/two_surfaces.md); about dx is a sensible range. "
                                      "Unset: none"),
                      [](TomlReader& r, Scene& s)
                      {
                        if (s.contact_range && !s.pair && s.boundary == "none")
                          r.fail("contact.range", "acts between two capsules (capsule.pair) or "
                                                  "a capsule and a wall (boundary.type): there "
                                                  "is neither here");
                      })));
  keys.push_back(when_contact(then(number("contact.strength", &Scene::contact_strength, 1e-3, 1e3, false,
                             "the repulsion's traction at zero gap, in G_s/ell (about the "
                             "membrane's own traction at unit strain)"),
                      [](TomlReader& r, Scene& s)
                      {
                        if (present(r, "contact.strength") && !s.contact_range)
                          r.fail("contact.strength", "needs contact.range (the repulsion is off "
                                                     "without it)");
                      })));

  // [output]
  keys.push_back(no_setting(string("output.dir", &Scene::out_dir,
                                   "output directory (--out overrides it)")));
  keys.push_back(boolean("output.fields", &Scene::fields, "write fields.xdmf/.h5 for ParaView"));
  keys.push_back(optional_number("output.fields_interval", &Scene::fields_interval, 0, inf, true,
                                 "flow time between field frames", "t_end/40"));
  keys.push_back(no_setting(optional_number(
      "output.checkpoint_interval", &Scene::checkpoint_interval, 0, inf, true,
      "a checkpoint (DIR/checkpoint/) every this much flow time; resume with --resume")));
  keys.push_back(no_setting(number("output.checkpoint_minutes", &Scene::checkpoint_minutes, 0,
                                   1e6, false,
                                   "and every this many minutes of wall-clock time (0: none "
                                   "by the clock); also on SIGINT/SIGTERM")));

  // [stop] run-away detection and the steady stop
  keys.push_back(number("stop.max_volume_change", &Scene::max_volume_change, 0, 1, true,
                        "stop as unstable beyond this relative volume change"));
  keys.push_back(number("stop.max_area_ratio", &Scene::max_area_ratio, 1, inf, true,
                        "stop as unstable beyond this area / initial area"));
  keys.push_back(optional_number("stop.steady_tolerance", &Scene::steady_tolerance, 1e-12, 1,
                                 false,
                                 "stop before t_end once steady: over the last "
                                 "stop.steady_window the range of D12 is below this times D12 "
                                 "and that of Theta below this times pi"));
  keys.push_back(then(number("stop.steady_window", &Scene::steady_window, 1, 1e6, false,
                             "flow time over which steadiness is judged (at least 1: a "
                             "capsule's shape relaxes over times of order one flow time, so a "
                             "shorter window cannot show it settled; the range is judged once "
                             "the window holds 5 steps)"),
                      [](TomlReader& r, Scene& s)
                      {
                        if (!s.until_steady || s.t_end > s.steady_window)
                          return;
                        // The steady stop judges the last stop.steady_window of flow time:
                        // a run that ends before one window has passed can never be steady
                        // (issue 20: it reported ok).
                        const toml::node* te = r.root.at_path("time.t_end").node();
                        const bool t_max = !te || te->is_string();
                        r.fail(t_max ? "time.t_max" : "time.t_end",
                               fmt::format("= {} is not beyond stop.steady_window = {}: a "
                                           "run until steady judges the last window of flow "
                                           "time, so it could never settle; give a bound of "
                                           "several windows (the default time.t_max is 30)",
                                           s.t_end, s.steady_window));
                      }));
  keys.push_back(then(optional_number("stop.periodic_tolerance", &Scene::periodic_tolerance,
                                      1e-6, 0.5, false,
                                      "with time.t_end = \"steady\", also stop once Theta "
                                      "oscillates periodically (swinging, tumbling, a "
                                      "sustained oscillation): over the last "
                                      "stop.periodic_window, two or more whole cycles whose "
                                      "periods and amplitudes agree within this (relative); "
                                      "capsule motion measures them"),
                      [](TomlReader& r, Scene& s)
                      {
                        if (s.periodic_tolerance && !s.until_steady)
                          r.fail("stop.periodic_tolerance",
                                 "needs time.t_end = \"steady\" (the stop ends a run that "
                                 "goes on until a steady or periodic state)");
                      }));
  keys.push_back(then(number("stop.periodic_window", &Scene::periodic_window, 0, 1e6, true,
                             "flow time over which periodicity is judged (it must hold two "
                             "cycles or more)"),
                      [](TomlReader& r, Scene& s)
                      {
                        if (s.periodic_tolerance && s.t_end <= s.periodic_window)
                          r.fail(present(r, "time.t_max") ? "time.t_max" : "stop.periodic_window",
                                 fmt::format("= {}: a periodic stop judges the last "
                                             "stop.periodic_window = {:g} of flow time, so "
                                             "time.t_max = {:g} must be beyond it",
                                             present(r, "time.t_max") ? s.t_end : s.periodic_window,
                                             s.periodic_window, s.t_end));
                      }));
  return keys;
}

/// Read the scene of @p source (a parsed file with its overrides).
Scene read_scene(std::shared_ptr<const SceneSource> source, const std::string& path,
                 const std::vector<std::string>& overrides)
{
  Scene s;
  s.file = path;
  s.base_dir = path.empty() ? "." : std::filesystem::path(path).parent_path().string();
  if (s.base_dir.empty())
    s.base_dir = ".";
  TomlReader r{source->root, source->where, {}};
  read_keys(scene_keys(), r, s, "capsule run --help");
  s.given = r.used;
  s.overrides = overrides;
  s.source = std::move(source);
  return s;
}
} // namespace

const std::vector<Key<Scene>>& scene_keys()
{
  static const std::vector<Key<Scene>> keys = make_scene_keys();
  return keys;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides)
{
  auto src = std::make_shared<SceneSource>();
  src->root = parse_toml_file(path);
  src->where = path.empty() ? "built-in defaults" : path;
  for (const auto& ov : overrides)
    apply_override(src->root, ov);
  if (!overrides.empty())
    src->where += " (with --set)";
  return read_scene(src, path, overrides);
}

Scene with_values(const Scene& scene,
                  const std::vector<std::pair<std::string, SceneValue>>& values)
{
  auto src = std::make_shared<SceneSource>();
  if (scene.source)
    *src = *scene.source;
  else
    src->where = scene.file.empty() ? "built-in defaults" : scene.file;
  if (src->where.find(" (with --set)") == std::string::npos)
    src->where += " (with --set)";
  std::vector<std::string> overrides = scene.overrides;
  for (const auto& [key, value] : values)
  {
    toml::table* t = &src->root;
    std::size_t start = 0;
    for (std::size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1)
    {
      const std::string part = key.substr(start, dot - start);
      if (!t->get(part))
        t->insert(part, toml::table{});
      t = t->get(part)->as_table();
      if (!t)
        throw SceneError("with_values: '" + part + "' of '" + key + "' is not a section");
    }
    const std::string leaf = key.substr(start);
    std::string text;
    if (const auto* v = std::get_if<std::string>(&value))
    {
      t->insert_or_assign(leaf, *v);
      std::ostringstream q;
      q << toml::value<std::string>(*v);
      text = q.str();
    }
    else if (const auto* d = std::get_if<double>(&value))
    {
      t->insert_or_assign(leaf, *d);
      text = fmt::format("{:.17g}", *d);
    }
    else
    {
      const bool b = std::get<bool>(value);
      t->insert_or_assign(leaf, b);
      text = b ? "true" : "false";
    }
    overrides.push_back(key + "=" + text);
  }
  return read_scene(src, scene.file, overrides);
}

std::map<std::string, std::string> scene_settings(const Scene& s)
{
  return keys_settings(scene_keys(), s);
}

std::string scene_keys_help()
{
  return keys_help(scene_keys(), "Scene keys (TOML; --set section.key=value overrides any of them):");
}

std::string scene_keys_markdown() { return keys_markdown(scene_keys()); }

} // namespace capsule::io
