#include "io/output_monitor.h"

#include "io/replaced_files.h"

#include "mesh/element.h"

#include "mesh/quadratic_triangle.h"

#include "geometry/node_normals.h"
#include "geometry/plane_section.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>
#include <cstring>
#include <fcntl.h>
#include <mpi.h>
#include <signal.h>
#include <unistd.h>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <tuple>

namespace capsule::io
{

OutputMonitor::OutputMonitor(const std::string& out_dir, const mesh::SurfaceMesh& reference,
                             double G_s, bool fields, double fields_interval, bool writer,
                             const nlohmann::json* resume,
                             const std::vector<std::string>& extra_history_columns)
    : _dir(out_dir), _m(reference),
      _flat(mesh::flat_triangles(reference.triangles, reference.order)),
      _G_s(G_s), _fields(fields), _writer(writer),
      _interval(fields_interval), _extra_history_columns(extra_history_columns)
{
  int ok = 1, output_error = 0;
  std::string msg;
  if (_writer)
  {
    try
    {
      open_outputs(resume);
    }
    catch (const OutputError& e)
    {
      // A full disk at the start: exit 4 like one later in the run, and no empty file
      // left behind.
      ok = 0, output_error = 1;
      msg = e.what();
      if (!resume)
        discard_new_files();
    }
    catch (const std::exception& e)
    {
      ok = 0;
      msg = e.what();
      if (!resume)
        discard_new_files(); // the earlier run's files back (a constructor that throws
                             // runs no destructor)
    }
  }
  if (resume && ok)
  {
    // Every rank decides when frames are due.
    _next = resume->at("next_frame").get<double>();
    _last_frame = resume->at("last_frame").get<double>();
  }
  int mpi = 0;
  MPI_Initialized(&mpi);
  if (mpi)
  {
    // The writer is rank 0: its verdict (and message) reaches every rank.
    MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Bcast(&output_error, 1, MPI_INT, 0, MPI_COMM_WORLD);
    int n = static_cast<int>(msg.size());
    MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
    msg.resize(n);
    MPI_Bcast(msg.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
  }
  if (!ok)
  {
    _lock.release();
    if (output_error)
      throw OutputError(msg);
    throw std::runtime_error(msg);
  }
}

OutputMonitor::~OutputMonitor()
{
  _xdmf.reset();
  _history.reset();
  // A run that ends (by an exception) before its first step: the earlier run's files
  // come back.
  if (_set_aside && !_started)
  {
    try
    {
      restore_earlier_run(_dir);
    }
    catch (const std::exception&)
    {
      // they stay in DIR/.replaced: the next run there puts them back
    }
  }
  _lock.release();
}

void OutputMonitor::started()
{
  if (_started)
    return;
  _started = true;
  if (_writer && _set_aside)
    drop_earlier_run(_dir);
}

void OutputMonitor::discard_new_files()
{
  _xdmf.reset();
  _history.reset();
  // Only what this run made: before the earlier run's files were set aside it made
  // none (issue 36: a full disk at the lock file removed the earlier run's history and
  // fields by name).
  if (!_set_aside)
    return;
  std::error_code ec;
  for (const char* f : {"history.csv", "fields.xdmf", "fields.h5"})
    std::filesystem::remove(std::filesystem::path(_dir) / f, ec);
  try
  {
    restore_earlier_run(_dir);
  }
  catch (const std::exception&)
  {
  }
  _set_aside = false;
}

void OutputMonitor::check_resumable(const nlohmann::json& resume) const
{
  namespace fs = std::filesystem;
  const fs::path hist = fs::path(_dir) / "history.csv";
  const long long need = resume.at("history_bytes").get<long long>();
  std::error_code ec;
  if (!fs::exists(hist, ec))
    throw std::runtime_error("'" + hist.string() + "' is missing: the stopped run's history up to "
                      "the checkpoint is gone, so it cannot be continued; nothing was "
                      "changed in '" + _dir + "'");
  const auto have = fs::file_size(hist, ec);
  if (ec || static_cast<long long>(have) < need)
    throw std::runtime_error("'" + hist.string() + "' has " + std::to_string(ec ? 0 : have)
                      + " bytes, fewer than the " + std::to_string(need) + " of the "
                      "checkpoint: it was changed after the checkpoint, so the run cannot be "
                      "continued; nothing was changed in '" + _dir + "'");
  if (_fields)
    XdmfWriter::check_resumable(_dir, "fields", resume.at("frames"), _m.num_triangles(),
                                _m.num_nodes(), static_cast<int>(_m.nodes_per_triangle()));
}

void OutputMonitor::open_outputs(const nlohmann::json* resume)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_symlink(_dir, ec) && !fs::exists(_dir, ec))
    throw std::runtime_error("the output directory '" + _dir + "' is a symbolic link to '"
                             + fs::read_symlink(_dir, ec).string()
                             + "', which does not exist: create that directory, or give "
                               "another --out");
  fs::create_directories(_dir, ec);
  if (ec || !fs::is_directory(_dir))
    throw std::runtime_error("cannot create the output directory '" + _dir + "'"
                             + (ec ? ": " + ec.message() : std::string()));
  // One run per directory: an flock on DIR/.lock (io/directory_lock.h).
  _lock = DirectoryLock(_dir);
  // A start that died before its first step left the earlier run's files aside.
  restore_earlier_run(_dir);
  if (resume)
  {
    // Every check first (issue 20): a refused resume leaves the stopped run's files as
    // they were.
    check_resumable(*resume);
    // Continue the files of the interrupted run: they hold everything up to the
    // checkpoint, and whatever the run wrote after it is written again.
    // The profiles of the checkpoint's frames stay; later ones (and the frame a stop
    // signal wrote after the checkpoint) go.
    std::set<std::string> kept;
    for (const auto& fr : resume->at("frames"))
      for (const char* name : {"profile_xy", "profile_yz"})
        kept.insert(fmt::format("{}_t{:.4f}.csv", name, fr.at("t").get<double>()));
    for (const char* f : {"summary.json", "profile_xy.csv", "profile_yz.csv"})
      fs::remove(fs::path(_dir) / f, ec);
    const fs::path pdir = fs::path(_dir) / "profiles";
    if (fs::is_directory(pdir))
      for (const auto& e : fs::directory_iterator(pdir, ec))
      {
        const std::string n = e.path().filename().string();
        if (n.rfind("profile_", 0) == 0 && e.path().extension() == ".csv" && !kept.count(n))
          fs::remove(e.path(), ec);
      }
    _history = std::make_unique<HistoryWriter>((fs::path(_dir) / "history.csv").string(),
                                               resume->at("history_bytes").get<long long>(),
                                               _extra_history_columns);
    if (_fields)
      _xdmf = std::make_unique<XdmfWriter>(_dir, "fields", _m.num_triangles(), _m.num_nodes(),
                                           resume->at("frames"),
                                           static_cast<int>(_m.nodes_per_triangle()));
    return;
  }
  // The files of an earlier run in this directory (its checkpoint too): none may sit
  // beside the new ones. They are set aside (DIR/.replaced), put back if this run cannot
  // start, and deleted once it has (started()).
  set_aside_earlier_run(_dir);
  _set_aside = true;
  _history = std::make_unique<HistoryWriter>((fs::path(_dir) / "history.csv").string(),
                                             _extra_history_columns);
  if (_fields)
    _xdmf = std::make_unique<XdmfWriter>(_dir, "fields", _m.triangles, _m.num_nodes(),
                                         static_cast<int>(_m.nodes_per_triangle()));
}

nlohmann::json OutputMonitor::state()
{
  nlohmann::json j{{"next_frame", _next}, {"last_frame", _last_frame},
                   {"history_bytes", 0}, {"frames", nlohmann::json::array()}};
  if (_history)
  {
    _history->sync();
    j["history_bytes"] = _history->size();
  }
  if (_xdmf)
    j["frames"] = _xdmf->frames_json();
  return j;
}

void OutputMonitor::history(double t, const geometry::ShapeMeasures& shape,
                            std::span<const double> extra)
{
  if (_history)
    _history->write(t, shape, extra);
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
  auto n = geometry::node_normals(x, _flat);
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
  std::error_code ec;
  std::filesystem::create_directories(pdir, ec);
  if (ec)
    throw OutputError("cannot create '" + pdir.string() + "': " + ec.message());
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
    std::ostringstream f;
    f << cols << "\n";
    f.precision(10);
    for (const auto& sg : geometry::plane_section(x, _flat, axis, shape.centroid[axis]))
      f << sg[0] << ',' << sg[1] << ',' << sg[2] << ',' << sg[3] << '\n';
    write_file_atomically(
        (std::filesystem::path(dir) / (std::string(name) + suffix + ".csv")).string(), f.str());
  }
}

} // namespace capsule::io
