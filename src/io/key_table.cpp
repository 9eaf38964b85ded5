#include "io/key_table.h"

#include <cmath>
#include <fmt/format.h>
#include <sstream>

namespace capsule::io
{

std::string short_number(double v)
{
  std::string s = fmt::format("{:g}", v);
  const auto e = s.find('e');
  if (e == std::string::npos)
    return s;
  std::string mant = s.substr(0, e), exp = s.substr(e + 1);
  const bool neg = exp[0] == '-';
  exp = exp.substr(exp[0] == '-' || exp[0] == '+' ? 1 : 0);
  while (exp.size() > 1 && exp[0] == '0')
    exp.erase(0, 1);
  return mant + "e" + (neg ? "-" : "") + exp;
}

std::string shown_default(const std::string& text)
{
  try
  {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size())
      return short_number(v);
  }
  catch (const std::exception&)
  {
  }
  return text;
}

std::string range_text(double lo, double hi, bool lo_open)
{
  if (!std::isfinite(hi))
    return fmt::format("{} {}", lo_open ? ">" : ">=", short_number(lo));
  return fmt::format("{}{}, {}]", lo_open ? "(" : "[", short_number(lo), short_number(hi));
}

std::string key_help_entry(const std::string& name, const std::string& help,
                           const std::string& range, const std::string& default_text)
{
  constexpr std::size_t indent = 26, width = 79;
  std::string text = help;
  if (!range.empty())
    text += (text.empty() ? "" : "; ") + std::string("values: ") + range;
  std::vector<std::string> lines;
  std::string line;
  std::istringstream words(text);
  for (std::string w; words >> w;)
  {
    if (!line.empty() && indent + line.size() + 1 + w.size() > width)
      lines.push_back(line), line.clear();
    line += (line.empty() ? "" : " ") + w;
  }
  if (!line.empty() || lines.empty())
    lines.push_back(line);
  const std::string d = default_text.empty() ? "" : " [" + default_text + "]";
  if (indent + lines.back().size() + d.size() > width)
    lines.push_back("");
  if (!d.empty())
  {
    const std::size_t used = indent + lines.back().size() + d.size();
    lines.back() += std::string(used < width ? width - used : 0, ' ') + d;
  }
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i)
  {
    std::string head = i == 0 ? "  " + name : "";
    if (head.size() + 1 > indent && i == 0)
    {
      out += head + "\n";
      head.clear();
    }
    out += head + std::string(indent - head.size(), ' ') + lines[i] + "\n";
  }
  return out;
}

std::string markdown_cell(const std::string& text)
{
  std::string out;
  for (char c : text)
  {
    if (c == '|')
      out += "\\|";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out;
}

} // namespace capsule::io
