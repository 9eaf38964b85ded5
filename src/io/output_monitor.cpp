#include "io/output_monitor.h"

#include "geometry/node_normals.h"
#include "geometry/plane_section.h"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <tuple>

namespace capsule::io
{

OutputMonitor::OutputMonitor(const std::string& out_dir, const mesh::SurfaceMesh& reference,
                             double G_s, bool fields, double fields_interval, bool writer)
    : _dir(out_dir), _m(reference), _G_s(G_s), _fields(fields), _writer(writer),
      _interval(fields_interval)
{
  if (!_writer)
    return;
  std::filesystem::create_directories(_dir);
  _history = std::make_unique<HistoryWriter>((std::filesystem::path(_dir) / "history.csv").string());
  if (_fields)
    _xdmf = std::make_unique<XdmfWriter>(_dir, "fields", _m.triangles, _m.num_nodes());
}

void OutputMonitor::history(double t, const geometry::ShapeMeasures& shape)
{
  if (_history)
    _history->write(t, shape);
}

bool OutputMonitor::frame_due(double t) const { return _fields && t >= _next - 1e-12; }

double OutputMonitor::next_frame_time() const { return _fields ? _next : INFINITY; }

void OutputMonitor::frame(double t, std::span<const double> x, std::span<const double> q,
                          std::span<const double> tens, const geometry::ShapeMeasures& shape)
{
  _last_frame = t;
  _next += _interval;
  if (!_xdmf)
    return;
  const std::size_t nn = _m.num_nodes();
  std::vector<double> disp(3 * nn), qn(nn);
  auto n = geometry::node_normals(x, _m.triangles);
  for (std::size_t i = 0; i < nn; ++i)
  {
    for (int d = 0; d < 3; ++d)
      disp[3 * i + d] = x[3 * i + d] - _m.x[3 * i + d];
    qn[i] = (q[3 * i] * n[3 * i] + q[3 * i + 1] * n[3 * i + 1] + q[3 * i + 2] * n[3 * i + 2])
            / _G_s;
  }
  _xdmf->begin_frame(t, x);
  _xdmf->node_field("displacement", disp, 3);
  _xdmf->node_field("load", q, 3);
  _xdmf->node_field("normal_load_over_Gs", qn, 1);
  std::vector<double> t1(tens.size() / 2), t2(tens.size() / 2);
  for (std::size_t e = 0; e < t1.size(); ++e)
    t1[e] = tens[2 * e] / _G_s, t2[e] = tens[2 * e + 1] / _G_s;
  _xdmf->cell_field("tension1_over_Gs", t1, 1);
  _xdmf->cell_field("tension2_over_Gs", t2, 1);
  _xdmf->end_frame();
  // The profiles of every frame (wrinkle analysis over time, Sec. IV D).
  const auto pdir = std::filesystem::path(_dir) / "profiles";
  std::filesystem::create_directories(pdir);
  profiles(pdir.string(), fmt::format("_t{:.4f}", t), x, shape);
}

void OutputMonitor::final_profiles(std::span<const double> x, const geometry::ShapeMeasures& shape)
{
  if (_writer)
    profiles(_dir, "", x, shape);
}

void OutputMonitor::profiles(const std::string& dir, const std::string& suffix,
                             std::span<const double> x, const geometry::ShapeMeasures& shape) const
{
  // Sections of the shape by the shear plane (z = z_c) and the yz plane (x = x_c).
  for (auto [axis, name, cols] : {std::tuple{2, "profile_xy", "x0,y0,x1,y1"},
                                  std::tuple{0, "profile_yz", "y0,z0,y1,z1"}})
  {
    std::ofstream f(std::filesystem::path(dir) / (std::string(name) + suffix + ".csv"));
    f << cols << "\n";
    f.precision(10);
    for (const auto& sg : geometry::plane_section(x, _m.triangles, axis, shape.centroid[axis]))
      f << sg[0] << ',' << sg[1] << ',' << sg[2] << ',' << sg[3] << '\n';
  }
}

} // namespace capsule::io
