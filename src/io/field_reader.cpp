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

namespace
{
/// fields.xdmf of @p dir: its text and its frames (time, offset of the frame's grid).
struct FrameIndex
{
  std::string xdmf, h5, text;
  std::vector<std::pair<double, std::size_t>> times;
};

FrameIndex index_frames(const std::string& dir)
{
  FrameIndex ix;
  ix.xdmf = (std::filesystem::path(dir) / "fields.xdmf").string();
  ix.h5 = (std::filesystem::path(dir) / "fields.h5").string();
  std::ifstream f(ix.xdmf);
  if (!f)
    throw std::runtime_error("cannot read '" + ix.xdmf + "' (run with output.fields = true)");
  std::stringstream ss;
  ss << f.rdbuf();
  ix.text = ss.str();
  // Frames in order: <Time Value="..."/> then the datasets of that grid.
  const std::regex tre("<Time Value=\"([^\"]+)\"/>");
  for (auto it = std::sregex_iterator(ix.text.begin(), ix.text.end(), tre);
       it != std::sregex_iterator(); ++it)
    ix.times.push_back({std::stod((*it)[1]), std::size_t(it->position())});
  if (ix.times.empty())
    throw std::runtime_error("'" + ix.xdmf + "' lists no frames");
  return ix;
}

/// Frames @p which of @p ix read from fields.h5 (positions; node fields unless
/// @p positions_only).
std::vector<FieldFrame> read_frames(const FrameIndex& ix, const std::vector<std::size_t>& which,
                                    bool positions_only)
{
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fopen(ix.h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0)
    throw std::runtime_error("cannot open '" + ix.h5 + "'");
  auto read = [&](const std::string& path)
  {
    hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    if (ds < 0)
      throw std::runtime_error("'" + ix.h5 + "' has no dataset " + path);
    hid_t sp = H5Dget_space(ds);
    const auto n = H5Sget_simple_extent_npoints(sp);
    std::vector<double> v(std::size_t(std::max<hssize_t>(n, 0)));
    const herr_t r = H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Sclose(sp);
    H5Dclose(ds);
    if (r < 0)
      throw std::runtime_error("cannot read " + path + " of '" + ix.h5 + "'");
    return v;
  };
  std::vector<FieldFrame> frames;
  try
  {
    const std::regex geo("<Geometry[^>]*>\\s*<DataItem[^>]*>[^:<]*:([^<]+)</DataItem>");
    const std::regex att("<Attribute Name=\"([^\"]+)\"[^>]*Center=\"Node\">\\s*<DataItem[^>]*>[^:<]*:([^<]+)</DataItem>");
    for (std::size_t k : which)
    {
      const std::size_t a = ix.times[k].second,
                        b = k + 1 < ix.times.size() ? ix.times[k + 1].second : ix.text.size();
      const std::string grid = ix.text.substr(a, b - a);
      FieldFrame fr;
      fr.t = ix.times[k].first;
      std::smatch m;
      if (!std::regex_search(grid, m, geo))
        throw std::runtime_error("'" + ix.xdmf + "': frame without geometry");
      fr.position = read(m[1]);
      if (!positions_only)
        for (auto it = std::sregex_iterator(grid.begin(), grid.end(), att);
             it != std::sregex_iterator(); ++it)
          fr.node_fields[(*it)[1]] = read((*it)[2]);
      frames.push_back(std::move(fr));
    }
  }
  catch (...)
  {
    H5Fclose(file);
    throw;
  }
  H5Fclose(file);
  return frames;
}
} // namespace

FieldFrame read_field_frame(const std::string& dir, double t)
{
  const FrameIndex ix = index_frames(dir);
  std::size_t best = 0;
  for (std::size_t k = 0; k < ix.times.size(); ++k)
    if (std::abs(ix.times[k].first - t) < std::abs(ix.times[best].first - t))
      best = k;
  return read_frames(ix, {best}, false).front();
}

std::vector<FieldFrame> read_field_positions(const std::string& dir)
{
  const FrameIndex ix = index_frames(dir);
  std::vector<std::size_t> all(ix.times.size());
  for (std::size_t k = 0; k < all.size(); ++k)
    all[k] = k;
  return read_frames(ix, all, true);
}

} // namespace capsule::io
