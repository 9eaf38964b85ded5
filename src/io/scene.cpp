#include "io/scene.h"

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <toml++/toml.h>

namespace capsule::io
{
namespace
{
struct Reader
{
  const toml::table& root;
  std::string where; // file name for messages
  std::set<std::string> used;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const
  {
    throw SceneError(where + ": key '" + key + "' " + what);
  }

  const toml::node* find(const std::string& key)
  {
    const toml::node* n = root.at_path(key).node();
    if (n)
      used.insert(key);
    return n;
  }

  void number(const std::string& key, double& out, double lo, double hi, bool lo_open)
  {
    const toml::node* n = find(key);
    if (!n)
      return;
    std::optional<double> v = n->value<double>();
    if (!n->is_number() || !v)
      fail(key, "must be a number");
    if (!std::isfinite(*v) || *v > hi || (lo_open ? *v <= lo : *v < lo))
    {
      std::ostringstream s;
      s << "= " << *v << " is out of range: expected " << (lo_open ? "> " : ">= ") << lo;
      if (std::isfinite(hi))
        s << " and <= " << hi;
      fail(key, s.str());
    }
    out = *v;
  }

  void integer(const std::string& key, int& out, int lo, int hi)
  {
    const toml::node* n = find(key);
    if (!n)
      return;
    if (!n->is_integer())
      fail(key, "must be an integer");
    auto v = *n->value<std::int64_t>();
    if (v < lo || v > hi)
      fail(key, "= " + std::to_string(v) + " is out of range [" + std::to_string(lo) + ", "
                    + std::to_string(hi) + "]");
    out = static_cast<int>(v);
  }

  void string(const std::string& key, std::string& out)
  {
    const toml::node* n = find(key);
    if (!n)
      return;
    if (!n->is_string())
      fail(key, "must be a string");
    out = *n->value<std::string>();
  }

  void boolean(const std::string& key, bool& out)
  {
    const toml::node* n = find(key);
    if (!n)
      return;
    if (!n->is_boolean())
      fail(key, "must be true or false");
    out = *n->value<bool>();
  }
};

void collect_leaves(const toml::table& t, const std::string& prefix,
                    std::vector<std::string>& out)
{
  for (const auto& [k, v] : t)
  {
    std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table())
      collect_leaves(*sub, key, out);
    else
      out.push_back(key);
  }
}

/// Insert "a.b.c = value" into root.
void apply_override(toml::table& root, const std::string& ov)
{
  auto eq = ov.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set '" + ov + "': expected section.key=value");
  std::string key = ov.substr(0, eq), value = ov.substr(eq + 1);
  while (!key.empty() && key.back() == ' ')
    key.pop_back();
  std::vector<std::string> parts;
  std::stringstream ks(key);
  for (std::string p; std::getline(ks, p, '.');)
  {
    if (p.empty())
      throw SceneError("--set '" + ov + "': empty name in key '" + key + "'");
    parts.push_back(p);
  }
  toml::table parsed;
  try
  {
    parsed = toml::parse("v = " + value);
  }
  catch (const toml::parse_error&)
  {
    parsed = toml::table{{"v", value}}; // a bare word: take it as a string
  }
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i)
  {
    auto* n = t->get(parts[i]);
    if (!n)
    {
      t->insert(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table())
      throw SceneError("--set '" + ov + "': '" + parts[i] + "' is not a section");
    t = n->as_table();
  }
  t->insert_or_assign(parts.back(), *parsed.get("v"));
}
} // namespace

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides)
{
  Scene s;
  toml::table root;
  std::string where = "built-in defaults";
  if (!path.empty())
  {
    if (!std::filesystem::exists(path))
      throw SceneError("scene file '" + path + "' does not exist");
    try
    {
      root = toml::parse_file(path);
    }
    catch (const toml::parse_error& e)
    {
      std::ostringstream m;
      m << path << ":" << e.source().begin.line << ":" << e.source().begin.column
        << ": TOML syntax error: " << e.description();
      throw SceneError(m.str());
    }
    s.file = path;
    s.base_dir = std::filesystem::path(path).parent_path().string();
    if (s.base_dir.empty())
      s.base_dir = ".";
    where = path;
  }
  else
    s.base_dir = ".";
  for (const auto& ov : overrides)
    apply_override(root, ov);
  if (!overrides.empty())
    where += " (with --set)";

  Reader r{root, where, {}};
  const double inf = INFINITY;
  r.string("capsule.mesh", s.mesh);
  r.number("capsule.radius", s.radius, 0, inf, true);
  r.string("capsule.law", s.law);
  if (const toml::node* n = root.at_path("capsule.law_parameters").node())
  {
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
  }
  r.number("flow.Ca_s", s.Ca_s, 0, inf, true);
  r.number("time.t_end", s.t_end, 0, inf, true);
  if (root.at_path("time.dt").node())
  {
    double dt = 0;
    r.number("time.dt", dt, 0, s.t_end, true);
    s.dt = dt;
  }
  r.string("time.scheme", s.scheme);
  if (s.scheme != "euler")
    r.fail("time.scheme", "= \"" + s.scheme + "\" is not a known scheme (available: euler)");
  r.number("fluid.near_factor", s.near_factor, 0.5, 100, false);
  r.integer("fluid.singular_points", s.singular_points, 1, 64);
  r.string("output.dir", s.out_dir);
  r.boolean("output.fields", s.fields);
  if (root.at_path("output.fields_interval").node())
  {
    double fi = 0;
    r.number("output.fields_interval", fi, 0, inf, true);
    s.fields_interval = fi;
  }
  r.number("stop.max_volume_change", s.max_volume_change, 0, 1, true);
  r.number("stop.max_area_ratio", s.max_area_ratio, 1, inf, true);

  std::vector<std::string> leaves;
  collect_leaves(root, "", leaves);
  for (const auto& k : leaves)
    if (!r.used.count(k))
      throw SceneError(where + ": unknown key '" + k + "' (see 'capsule run --help')");
  return s;
}

std::string scene_keys_help()
{
  return R"(Scene keys (TOML; --set section.key=value overrides any of them):
  capsule.mesh            "icosphere:N_E" (N_E = 320, 1280, 5120, 20480, ...),
                          "octasphere:N_E" (512, 2048, 8192, ...), or a gmsh
                          .geo/.msh path relative to the scene     [icosphere:1280]
  capsule.radius          radius ell of the sphere meshes (length unit)     [1]
  capsule.law             membrane law, see 'capsule laws'                 [hooke]
  capsule.law_parameters  table of the law's constants, e.g. { C = 1.0 }
  flow.Ca_s               surface capillary number mu gamma_dot ell / G_s   [0.6]
  time.t_end              end time, in 1/gamma_dot                          [4]
  time.dt                 time step; unset: Eq. 19, dt = 0.5 * 0.3 dx Ca_s / ell
  time.scheme             euler (explicit Euler, Eq. 15)                    [euler]
  fluid.near_factor       accurate quadrature within this many element
                          diameters of the target                          [2]
  fluid.singular_points   Gauss points on elements touching the target      [8]
  output.dir              output directory (--out overrides it)            [out]
  output.fields           write fields.xdmf/.h5 for ParaView                [true]
  output.fields_interval  time between field frames                  [t_end/40]
  stop.max_volume_change  stop as unstable beyond this relative volume change [0.05]
  stop.max_area_ratio     stop as unstable beyond this area / initial area  [4]
)";
}

} // namespace capsule::io
