// Key tables: every key of a TOML scene written once - its name, type, range, default,
// meaning, how it is read (with its checks against the keys read before it) and what it
// contributes to a run's identity. The reader, --help and the settings echo are all
// generated from one table (scene_keys.h for `capsule run`, make_static_keys in
// driver/static_scene.cpp for `capsule static`).
#pragma once

#include "io/toml_reader.h"

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace capsule::io
{

/// The settings of a run as key -> exact value text (doubles in shortest round-trip form).
using Settings = std::map<std::string, std::string>;

/// One key of a scene struct @p S.
template <class S>
struct Key
{
  std::string name;  ///< dotted name, "section.key"
  std::string type;  ///< what the value is: number, integer, string, boolean, table, ...
  std::string range; ///< valid values as --help shows them ("[1e-6, 1e6]", "a | b")
  /// Shown default; nullopt: the key's own setting of a default-constructed S; "": none.
  std::optional<std::string> default_text;
  std::string help; ///< what it means (one paragraph; --help wraps it)
  /// Read the key from @p r into @p s (absent: leave the default), and check it against
  /// the keys read before it in the table; throws SceneError naming the key.
  std::function<void(TomlReader& r, S& s)> read;
  /// Add what the key contributes to a run's identity; empty: it changes no number.
  std::function<void(const S& s, Settings& out)> settings;
};

/// @p v for --help: "%g" with the exponent's sign and zeros dropped (1e-6, 1e7, 0.25).
std::string short_number(double v);

/// A default as --help shows it: numbers through short_number, other text as it is.
std::string shown_default(const std::string& text);

/// The text of a number range check of TomlReader::number: "[lo, hi]" or "(lo, hi]",
/// "> lo" for hi = inf.
std::string range_text(double lo, double hi, bool lo_open);

/// One --help entry: the name, its help and range wrapped at 79 columns from column 26,
/// the default in brackets at the end.
std::string key_help_entry(const std::string& name, const std::string& help,
                           const std::string& range, const std::string& default_text);

/// The default of @p k as --help shows it ("" for none).
template <class S>
std::string key_default(const Key<S>& k)
{
  std::string d;
  if (k.default_text)
    d = *k.default_text;
  else if (k.settings)
  {
    Settings m;
    k.settings(S{}, m);
    if (auto it = m.find(k.name); it != m.end() && it->second != "unset")
      d = it->second;
  }
  return shown_default(d);
}

/// Every key of @p keys as --help shows them, under @p title.
template <class S>
std::string keys_help(const std::vector<Key<S>>& keys, const std::string& title)
{
  std::string out = title + "\n";
  for (const auto& k : keys)
    out += key_help_entry(k.name, k.help, k.range, key_default(k));
  return out;
}

/// @p text for a Markdown table cell: '|' escaped, line breaks as spaces.
std::string markdown_cell(const std::string& text);

/// Every key of @p keys as a Markdown table (key, type, values, default, meaning): the
/// same entries as keys_help, for the docs' generated reference (`capsule keys`).
template <class S>
std::string keys_markdown(const std::vector<Key<S>>& keys)
{
  std::string out = "| key | type | values | default | meaning |\n|---|---|---|---|---|\n";
  for (const auto& k : keys)
  {
    const std::string d = key_default(k);
    out += "| `" + k.name + "` | " + markdown_cell(k.type) + " | " + markdown_cell(k.range)
           + " | " + (d.empty() ? std::string() : "`" + markdown_cell(d) + "`") + " | "
           + markdown_cell(k.help) + " |\n";
  }
  return out;
}

/// Read every key of @p keys in table order, then refuse keys of the file that no entry
/// read (naming @p help, where the keys are listed).
template <class S>
void read_keys(const std::vector<Key<S>>& keys, TomlReader& r, S& s, const std::string& help)
{
  for (const auto& k : keys)
    k.read(r, s);
  r.reject_unknown(help);
}

/// The settings of @p s: what every key of @p keys contributes.
template <class S>
Settings keys_settings(const std::vector<Key<S>>& keys, const S& s)
{
  Settings m;
  for (const auto& k : keys)
    if (k.settings)
      k.settings(s, m);
  return m;
}

} // namespace capsule::io
