#include "io/output.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace capsule::io
{

HistoryWriter::HistoryWriter(const std::string& path) : _f(path)
{
  if (!_f)
    throw std::runtime_error("cannot write '" + path + "'");
  _f << "t,D12,theta_over_pi,L1,L2,L3,volume,area\n";
  _f.precision(12);
  _f.flush();
}

void HistoryWriter::write(double t, const geometry::ShapeMeasures& s)
{
  _f << t << ',' << s.D12 << ',' << s.theta / M_PI << ',' << s.L1 << ',' << s.L2 << ','
     << s.L3 << ',' << s.volume << ',' << s.area << '\n';
  _f.flush();
}

void write_json_atomically(const std::string& path, const nlohmann::json& j)
{
  std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f)
      throw std::runtime_error("cannot write '" + tmp + "'");
    f << j.dump(2) << '\n';
  }
  std::filesystem::rename(tmp, path);
}

} // namespace capsule::io
