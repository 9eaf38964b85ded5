#include "io/field_reader.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <hdf5.h>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace capsule::io
{

FieldFrame read_field_frame(const std::string& dir, double t)
{
  const auto xdmf = (std::filesystem::path(dir) / "fields.xdmf").string();
  const auto h5 = (std::filesystem::path(dir) / "fields.h5").string();
  std::ifstream f(xdmf);
  if (!f)
    throw std::runtime_error("cannot read '" + xdmf + "' (run with output.fields = true)");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  // Frames in order: <Time Value="..."/> then the datasets of that grid.
  std::vector<std::pair<double, std::size_t>> times; // (t, position in text)
  const std::regex tre("<Time Value=\"([^\"]+)\"/>");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), tre); it != std::sregex_iterator(); ++it)
    times.push_back({std::stod((*it)[1]), std::size_t(it->position())});
  if (times.empty())
    throw std::runtime_error("'" + xdmf + "' lists no frames");
  std::size_t best = 0;
  for (std::size_t k = 0; k < times.size(); ++k)
    if (std::abs(times[k].first - t) < std::abs(times[best].first - t))
      best = k;
  const std::size_t a = times[best].second,
                    b = best + 1 < times.size() ? times[best + 1].second : text.size();
  const std::string grid = text.substr(a, b - a);
  FieldFrame fr;
  fr.t = times[best].first;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0)
    throw std::runtime_error("cannot open '" + h5 + "'");
  auto read = [&](const std::string& path)
  {
    hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    if (ds < 0)
      throw std::runtime_error("'" + h5 + "' has no dataset " + path);
    hid_t sp = H5Dget_space(ds);
    const auto n = H5Sget_simple_extent_npoints(sp);
    std::vector<double> v(std::size_t(std::max<hssize_t>(n, 0)));
    const herr_t r = H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(sp);
    H5Dclose(ds);
    if (r < 0)
      throw std::runtime_error("cannot read " + path + " of '" + h5 + "'");
    return v;
  };
  try
  {
    const std::regex geo("<Geometry[^>]*>\\s*<DataItem[^>]*>[^:<]*:([^<]+)</DataItem>");
    std::smatch m;
    if (!std::regex_search(grid, m, geo))
      throw std::runtime_error("'" + xdmf + "': frame without geometry");
    fr.position = read(m[1]);
    const std::regex att("<Attribute Name=\"([^\"]+)\"[^>]*Center=\"Node\">\\s*<DataItem[^>]*>[^:<]*:([^<]+)</DataItem>");
    for (auto it = std::sregex_iterator(grid.begin(), grid.end(), att); it != std::sregex_iterator(); ++it)
      fr.node_fields[(*it)[1]] = read((*it)[2]);
  }
  catch (...)
  {
    H5Fclose(file);
    throw;
  }
  H5Fclose(file);
  return fr;
}

} // namespace capsule::io
