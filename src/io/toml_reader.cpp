#include "io/toml_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <filesystem>
#include <sstream>
#include <utility>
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

namespace
{
/// Keys nested deeper than this are refused before parsing (toml++ recurses per level:
/// a 50 000-part dotted key overflowed the stack).
constexpr int max_key_depth = 32;
/// Scene files larger than this are refused (a scene is a few hundred bytes).
constexpr std::uintmax_t max_scene_bytes = 1 << 20;

/// Throw if a line's key part (before '=', or a [table] header) has more than
/// max_key_depth dotted parts.
void check_key_depth(const std::string& text, const std::string& where)
{
  std::istringstream in(text);
  std::string line;
  for (int no = 1; std::getline(in, line); ++no)
  {
    const auto eq = line.find('=');
    const std::string key = line.substr(0, eq);
    if (std::count(key.begin(), key.end(), '.') >= max_key_depth)
      throw SceneError(where + ":" + std::to_string(no) + ": a key nested deeper than "
                       + std::to_string(max_key_depth) + " levels");
  }
}

/// Throw if a non-ASCII byte stands outside a string or a comment. TOML 1.0 allows none
/// there (bare keys are ASCII); this scan gives the reader a clear message and line.
/// (toml++ 3.3's whitespace test reaches __builtin_unreachable on most code points of
/// U+00A1..U+0499 there: the scan refused them first, until the fuzzer found a third
/// way past it in issue 37's CI run. That guard is now shift_for_toml below, which does
/// not depend on modelling where toml++ looks.) A quote
/// opens a string only where TOML can have one (at the start of a line, or after '=',
/// '[', ',', '{' or '.' and blanks): toml++ reads a quote inside an invalid value (`x =
/// +e"...`) as part of that value and tests what follows as whitespace (a second fuzz
/// finding, issue 36), so non-ASCII text after such a quote is refused too.
void check_ascii_outside_strings(const std::string& text, const std::string& where)
{
  const std::size_t n = text.size();
  int line = 1;
  const std::size_t i0 = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0; // UTF-8 BOM
  auto starts = [&](std::size_t i, const char* s) { return text.compare(i, 3, s) == 0; };
  char prev = '\n'; // the last character before i other than a blank ('\n': a line start)
  for (std::size_t i = i0; i < n; ++i)
  {
    const char c = text[i];
    const char before = prev;
    if (c != ' ' && c != '\t')
      prev = c;
    if (c == '\n')
      ++line;
    else if (c == '#')
    {
      while (i + 1 < n && text[i + 1] != '\n')
        ++i;
    }
    else if ((c == '"' || c == '\'')
             && (before == '\n' || before == '=' || before == '[' || before == ','
                 || before == '{' || before == '.'))
    {
      const bool multi = i + 2 < n && starts(i, c == '"' ? "\"\"\"" : "'''");
      const bool escapes = c == '"';
      i += multi ? 3 : 1;
      for (; i < n; ++i)
      {
        if (text[i] == '\n')
        {
          ++line;
          if (!multi)
          {
            prev = '\n';
            break; // an unterminated string: toml++ reports it
          }
        }
        else if (escapes && text[i] == '\\')
        {
          // toml++ tests the character after a backslash, and in a multi-line string the
          // blanks and line breaks after a line-ending backslash and the first character
          // after them, as whitespace: a non-ASCII one there reaches the same unreachable
          // code (fuzz finding of issue 37's session, corpus_scene/ubsan_escaped_non_ascii).
          // TOML has no escape of a non-ASCII character; after a line-ending backslash
          // the text must go on with an ASCII character.
          auto non_ascii = [&](std::size_t k) { return k < n && static_cast<unsigned char>(text[k]) >= 0x80; };
          std::size_t k = i + 1;
          bool after_line_end = false;
          if (multi)
          {
            while (k < n && (text[k] == ' ' || text[k] == '\t'))
              ++k;
            if (k < n && (text[k] == '\n' || text[k] == '\r'))
            {
              after_line_end = true;
              while (k < n && (text[k] == ' ' || text[k] == '\t' || text[k] == '\n' || text[k] == '\r'))
                ++k;
            }
          }
          if (non_ascii(i + 1) || non_ascii(k))
            throw SceneError(where + ":" + std::to_string(line)
                             + (after_line_end
                                    ? ": a non-ASCII character right after a line-ending "
                                      "backslash in a string (start the continued text with "
                                      "an ASCII character)"
                                    : ": a backslash before a non-ASCII character in a string "
                                      "(TOML has no such escape)"));
          if (i + 1 < n && text[i + 1] == '\n')
            ++line;
          ++i;
        }
        else if (text[i] == c && (!multi || (i + 2 < n && starts(i, c == '"' ? "\"\"\"" : "'''"))))
        {
          if (multi)
          {
            i += 2;
            while (i + 1 < n && text[i + 1] == c) // """" closes with a quote inside
              ++i;
          }
          break;
        }
      }
    }
    else if (static_cast<unsigned char>(c) >= 0x80)
      throw SceneError(where + ":" + std::to_string(line)
                       + ": a non-ASCII character outside a string or comment (TOML keys and "
                         "values other than strings are ASCII)");
  }
}

/// The first @p n characters of @p s, with "..." if it was longer.
std::string shorten(const std::string& s, std::size_t n = 60)
{
  return s.size() <= n ? s : s.substr(0, n) + "...";
}

/// toml++ 3.3 tests characters outside strings (and some inside, after a backslash) with
/// is_non_ascii_horizontal_whitespace, whose table ends in __builtin_unreachable for
/// every non-whitespace code point of U+00A1..U+0499, U+2C6E..U+3067 and U+FBC6..U+FEFE
/// (undefined behaviour; tests/fuzz with UBSan found three ways in past the scan above).
/// So the parser never sees such a code point: every non-ASCII code point of the Basic
/// Multilingual Plane that toml++ does not read as whitespace is handed to it as
/// U+F0000 + c (Supplementary Private Use Area-A, where that test returns false before
/// its table), and the parsed strings and keys are mapped back. Both are non-whitespace,
/// non-control characters to TOML, so the parse is the same, with no unreachable code.
constexpr char32_t shifted_base = 0xF0000;

/// The non-ASCII characters toml++ 3.3 reads as whitespace (unicode_autogenerated.h).
bool toml_non_ascii_whitespace(char32_t c)
{
  return c == 0x85 || c == 0xA0 || c == 0x1680 || c == 0x180E || (c >= 0x2000 && c <= 0x200B)
         || c == 0x2028 || c == 0x2029 || c == 0x202F || c == 0x205F || c == 0x2060
         || c == 0x3000 || c == 0xFEFF;
}

/// The well-formed UTF-8 sequence at @p i of @p s: its code point and length, or
/// length 0 if the bytes there are not one (they are left to toml++, which reports them).
std::pair<char32_t, std::size_t> utf8_at(const std::string& s, std::size_t i)
{
  auto b = [&](std::size_t k) { return k < s.size() ? static_cast<unsigned char>(s[k]) : 0u; };
  auto cont = [&](std::size_t k) { return (b(k) & 0xC0u) == 0x80u; };
  const unsigned c0 = b(i);
  if (c0 >= 0xC2 && c0 <= 0xDF && cont(i + 1))
    return {((c0 & 0x1Fu) << 6) | (b(i + 1) & 0x3Fu), 2};
  if (c0 >= 0xE0 && c0 <= 0xEF && cont(i + 1) && cont(i + 2))
  {
    const char32_t c = ((c0 & 0x0Fu) << 12) | ((b(i + 1) & 0x3Fu) << 6) | (b(i + 2) & 0x3Fu);
    if (c >= 0x800 && (c < 0xD800 || c > 0xDFFF)) // not overlong, not a surrogate
      return {c, 3};
  }
  if (c0 >= 0xF0 && c0 <= 0xF4 && cont(i + 1) && cont(i + 2) && cont(i + 3))
  {
    const char32_t c = ((c0 & 0x07u) << 18) | ((b(i + 1) & 0x3Fu) << 12)
                       | ((b(i + 2) & 0x3Fu) << 6) | (b(i + 3) & 0x3Fu);
    if (c >= 0x10000 && c <= 0x10FFFF)
      return {c, 4};
  }
  return {0, 0};
}

void append_utf8(std::string& out, char32_t c)
{
  if (c < 0x80)
    out += static_cast<char>(c);
  else if (c < 0x800)
  {
    out += static_cast<char>(0xC0 | (c >> 6));
    out += static_cast<char>(0x80 | (c & 0x3F));
  }
  else if (c < 0x10000)
  {
    out += static_cast<char>(0xE0 | (c >> 12));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (c & 0x3F));
  }
  else
  {
    out += static_cast<char>(0xF0 | (c >> 18));
    out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (c & 0x3F));
  }
}

/// @p text with each non-whitespace non-ASCII BMP code point c as U+F0000 + c. Throws
/// (naming @p where and the line) on a code point of U+F0000..U+FFFFF or an escape
/// \U000Fxxxxx, which the mapping back could not tell apart.
std::string shift_for_toml(const std::string& text, const std::string& where)
{
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  int line = 1;
  for (std::size_t i = 0; i < text.size();)
  {
    const char ch = text[i];
    if (ch == '\n')
      ++line;
    if (ch == '\\' && i + 5 < text.size() && text[i + 1] == 'U' && text.compare(i + 2, 3, "000") == 0
        && (text[i + 5] == 'F' || text[i + 5] == 'f'))
      throw SceneError(where + ":" + std::to_string(line)
                       + ": an escape \\U000Fxxxx (Supplementary Private Use Area-A), which "
                         "Capsule's reader reserves");
    const auto [c, len] = utf8_at(text, i);
    if (len == 0)
    {
      out += ch;
      ++i;
      continue;
    }
    if (c >= shifted_base && c < 0x100000)
      throw SceneError(where + ":" + std::to_string(line)
                       + ": a character of the Supplementary Private Use Area-A "
                         "(U+F0000..U+FFFFF), which Capsule's reader reserves");
    if (c < 0x10000 && !toml_non_ascii_whitespace(c))
      append_utf8(out, shifted_base + c);
    else
      out.append(text, i, len);
    i += len;
  }
  return out;
}

/// @p s with every U+F0000 + c of shift_for_toml back as c.
std::string unshift(const std::string& s)
{
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();)
  {
    const auto [c, len] = utf8_at(s, i);
    if (len == 4 && c >= shifted_base && c < 0x100000)
      append_utf8(out, c - shifted_base);
    else
      out.append(s, i, len == 0 ? 1 : len);
    i += len == 0 ? 1 : len;
  }
  return out;
}

void unshift(toml::node& n);

void unshift(toml::table& t)
{
  std::vector<std::string> renamed;
  for (auto& [k, v] : t)
  {
    unshift(v);
    if (unshift(std::string(k.str())) != k.str())
      renamed.emplace_back(k.str());
  }
  for (const auto& k : renamed) // a quoted key with non-ASCII text
  {
    auto it = t.find(k);
    toml::key key(unshift(k), it->first.source());
    t.insert(std::move(key), std::move(it->second));
    t.erase(k);
  }
}

void unshift(toml::node& n)
{
  if (auto* s = n.as_string())
    s->get() = unshift(s->get());
  else if (auto* t = n.as_table())
    unshift(*t);
  else if (auto* a = n.as_array())
    for (auto& e : *a)
      unshift(e);
}

/// toml::parse of @p text (named @p where), without reaching toml++'s unreachable code.
toml::table parse_toml_text(const std::string& text, const std::string& where)
{
  toml::table t = toml::parse(shift_for_toml(text, where), where);
  unshift(t);
  return t;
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
    // The value as given, to the last digit (20.0000001 is not 20).
    std::string s = fmt::format("= {} is out of range: expected {} {}", *v, lo_open ? ">" : ">=", lo);
    if (std::isfinite(hi))
      s += fmt::format(" and <= {}", hi);
    fail(key, s);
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
  if (out.size() > 4096)
    fail(key, "= \"" + shorten(out) + "\" is " + std::to_string(out.size())
                  + " characters long (at most 4096)");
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
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st))
    throw SceneError("scene file '" + path + "' does not exist");
  if (fs::is_directory(st))
    throw SceneError("scene file '" + path + "' is a directory, not a TOML file");
  if (!fs::is_regular_file(st))
    throw SceneError("scene file '" + path + "' is not a regular file");
  const auto size = fs::file_size(path, ec);
  if (ec)
    throw SceneError("scene file '" + path + "' cannot be read");
  if (size > max_scene_bytes)
    throw SceneError("scene file '" + path + "' is " + std::to_string(size)
                     + " bytes; a scene is a small TOML file (at most 1 MiB)");
  std::ifstream f(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (!f && !f.eof())
    throw SceneError("scene file '" + path + "' cannot be read");
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw SceneError("scene file '" + path + "' is empty (an empty scene would run every "
                     "default silently; write at least one key, see 'capsule run --help')");
  check_key_depth(text, path);
  check_ascii_outside_strings(text, path);
  try
  {
    return parse_toml_text(text, path);
  }
  catch (const toml::parse_error& e)
  {
    std::ostringstream m;
    m << path << ":" << e.source().begin.line << ":" << e.source().begin.column
      << ": TOML syntax error: " << unshift(std::string(e.description()));
    throw SceneError(m.str());
  }
}

void apply_override(toml::table& root, const std::string& ov)
{
  if (ov.find_first_of("\n\r") != std::string::npos)
    throw SceneError("--set '" + shorten(ov) + "': contains a line break; give one "
                     "section.key=value per --set");
  auto eq = ov.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set '" + shorten(ov) + "': expected section.key=value");
  std::string key = ov.substr(0, eq), value = ov.substr(eq + 1);
  while (!key.empty() && key.back() == ' ')
    key.pop_back();
  std::vector<std::string> parts;
  std::stringstream ks(key);
  for (std::string p; std::getline(ks, p, '.');)
  {
    if (p.empty())
      throw SceneError("--set '" + shorten(ov) + "': empty name in key '" + shorten(key) + "'");
    parts.push_back(p);
  }
  if (parts.empty()) // a key of spaces only (found by fuzzing: back() of an empty vector)
    throw SceneError("--set '" + shorten(ov) + "': expected section.key=value");
  if (parts.size() > static_cast<std::size_t>(max_key_depth))
    throw SceneError("--set '" + shorten(ov) + "': a key nested deeper than "
                     + std::to_string(max_key_depth) + " levels");
  toml::table parsed;
  try
  {
    check_ascii_outside_strings("v = " + value, "--set");
    parsed = parse_toml_text("v = " + value, "--set");
  }
  catch (const SceneError&)
  {
    parsed = toml::table{{"v", value}}; // non-ASCII bare word (e.g. a path): a string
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
      throw SceneError("--set '" + shorten(ov) + "': '" + parts[i] + "' is not a section");
    t = n->as_table();
  }
  t->insert_or_assign(parts.back(), *parsed.get("v"));
}

} // namespace capsule::io
