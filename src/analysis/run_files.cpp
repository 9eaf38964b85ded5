#include "analysis/run_files.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace capsule::analysis
{

nlohmann::json read_run_summary(const std::string& dir)
{
  const std::filesystem::path d(dir);
  nlohmann::json summary;
  std::ifstream f(d / "summary.json");
  if (!f)
    throw std::runtime_error("cannot read '" + (d / "summary.json").string()
                             + "' (is this a finished capsule run directory?)");
  try
  {
    f >> summary;
    if (!summary.is_object())
      throw std::runtime_error("not a JSON object");
  }
  catch (const std::exception& e)
  {
    throw std::runtime_error("'" + (d / "summary.json").string() + "' is not a capsule "
                             "summary (" + e.what() + "); is the run finished, or the file "
                             "damaged?");
  }
  return summary;
}

std::vector<std::map<std::string, double>> read_history(const std::string& path)
{
  std::ifstream f(path);
  if (!f)
    throw std::runtime_error("cannot read '" + path + "' (is this a capsule run directory?)");
  std::string line;
  std::getline(f, line);
  std::vector<std::string> cols;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');)
      cols.push_back(c);
  }
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(f, line))
  {
    std::stringstream ss(line);
    std::map<std::string, double> r;
    std::size_t k = 0;
    for (std::string c; std::getline(ss, c, ',') && k < cols.size(); ++k)
      r[cols[k]] = std::strtod(c.c_str(), nullptr);
    if (k == cols.size())
      rows.push_back(r);
  }
  if (rows.empty())
    throw std::runtime_error("'" + path + "' has no rows");
  return rows;
}

} // namespace capsule::analysis
