#include "io/toml_reader.h"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <vector>

namespace capsule::io
{
namespace
{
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
} // namespace

void TomlReader::fail(const std::string& key, const std::string& what) const
{
  throw SceneError(where + ": key '" + key + "' " + what);
}

const toml::node* TomlReader::find(const std::string& key)
{
  const toml::node* n = root.at_path(key).node();
  if (n)
    used.insert(key);
  return n;
}

void TomlReader::number(const std::string& key, double& out, double lo, double hi, bool lo_open)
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

void TomlReader::integer(const std::string& key, int& out, int lo, int hi)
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

void TomlReader::string(const std::string& key, std::string& out)
{
  const toml::node* n = find(key);
  if (!n)
    return;
  if (!n->is_string())
    fail(key, "must be a string");
  out = *n->value<std::string>();
}

void TomlReader::boolean(const std::string& key, bool& out)
{
  const toml::node* n = find(key);
  if (!n)
    return;
  if (!n->is_boolean())
    fail(key, "must be true or false");
  out = *n->value<bool>();
}

void TomlReader::vector3(const std::string& key, std::array<double, 3>& out)
{
  const toml::node* n = find(key);
  if (!n)
    return;
  const auto* a = n->as_array();
  if (!a || a->size() != 3)
    fail(key, "must be an array of three numbers");
  for (std::size_t i = 0; i < 3; ++i)
  {
    auto v = (*a)[i].value<double>();
    if (!(*a)[i].is_number() || !v)
      fail(key, "must be an array of three numbers");
    out[i] = *v;
  }
}

void TomlReader::reject_unknown(const std::string& help) const
{
  std::vector<std::string> leaves;
  collect_leaves(root, "", leaves);
  for (const auto& k : leaves)
    if (!used.count(k))
      throw SceneError(where + ": unknown key '" + k + "' (see '" + help + "')");
}

toml::table parse_toml_file(const std::string& path)
{
  if (path.empty())
    return {};
  if (!std::filesystem::exists(path))
    throw SceneError("scene file '" + path + "' does not exist");
  try
  {
    return toml::parse_file(path);
  }
  catch (const toml::parse_error& e)
  {
    std::ostringstream m;
    m << path << ":" << e.source().begin.line << ":" << e.source().begin.column
      << ": TOML syntax error: " << e.description();
    throw SceneError(m.str());
  }
}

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

} // namespace capsule::io
