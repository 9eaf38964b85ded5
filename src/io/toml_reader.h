// Validated reading of TOML scene tables: every key read is recorded, so that unknown
// keys can be reported; errors throw SceneError naming the file and the key.
#pragma once

#include "io/scene.h"

#include <array>
#include <set>
#include <string>
#include <toml++/toml.h>

namespace capsule::io
{

/// Reads typed values at dotted paths of @p root; @p where names the file in messages.
struct TomlReader
{
  const toml::table& root;
  std::string where;
  std::set<std::string> used;

  /// Throw SceneError "WHERE: key 'KEY' WHAT".
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  /// The node at @p key (marked used), or nullptr.
  const toml::node* find(const std::string& key);
  /// Number in [lo, hi] (or (lo, hi] if lo_open); leaves @p out unchanged if absent.
  void number(const std::string& key, double& out, double lo, double hi, bool lo_open);
  /// Integer in [lo, hi].
  void integer(const std::string& key, int& out, int lo, int hi);
  /// String.
  void string(const std::string& key, std::string& out);
  /// Boolean.
  void boolean(const std::string& key, bool& out);
  /// Array of three numbers.
  void vector3(const std::string& key, std::array<double, 3>& out);
  /// Throw for the first key of root that was never read; @p help says where keys are listed.
  void reject_unknown(const std::string& help) const;
};

/// Parse @p path (or an empty table for "") into a table; SceneError names file and line.
toml::table parse_toml_file(const std::string& path);

/// Insert "a.b.c=value" (value in TOML syntax, bare words as strings) into @p root.
void apply_override(toml::table& root, const std::string& ov);

} // namespace capsule::io
