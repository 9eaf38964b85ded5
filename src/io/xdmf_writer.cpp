#include "io/xdmf_writer.h"

#include <fmt/format.h>

#include "io/output.h"
#include "mesh/element.h"

#include <filesystem>
#include <fstream>
#include <hdf5.h>
#include <sys/statvfs.h>
#include <sstream>
#include <stdexcept>

namespace capsule::io
{

XdmfWriter::XdmfWriter(const std::string& dir, const std::string& name,
                       std::span<const std::int32_t> triangles, std::size_t num_nodes,
                       int nodes_per_cell)
    : _nn(num_nodes), _nt(triangles.size() / nodes_per_cell), _npc(nodes_per_cell)
{
  _xdmf = (std::filesystem::path(dir) / (name + ".xdmf")).string();
  _h5name = name + ".h5";
  std::string h5path = (std::filesystem::path(dir) / _h5name).string();
  _h5path = h5path;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); // errors are reported by OutputError
  hid_t f = H5Fcreate(h5path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0)
    throw OutputError("cannot create '" + h5path + "'");
  _h5 = f;
  hsize_t dims[2] = {_nt, hsize_t(_npc)};
  hid_t space = H5Screate_simple(2, dims, nullptr);
  hid_t ds = H5Dcreate2(f, "/topology", H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT);
  const herr_t w = H5Dwrite(ds, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, triangles.data());
  H5Dclose(ds);
  H5Sclose(space);
  if (ds < 0 || w < 0 || H5Fflush(f, H5F_SCOPE_GLOBAL) < 0)
    throw OutputError("cannot write '" + h5path + "' (disk full or I/O error)");
}

XdmfWriter::XdmfWriter(const std::string& dir, const std::string& name,
                       std::size_t num_triangles, std::size_t num_nodes,
                       const nlohmann::json& frames, int nodes_per_cell)
    : _nn(num_nodes), _nt(num_triangles), _npc(nodes_per_cell)
{
  _xdmf = (std::filesystem::path(dir) / (name + ".xdmf")).string();
  _h5name = name + ".h5";
  _h5path = (std::filesystem::path(dir) / _h5name).string();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(_h5path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0)
    throw OutputError("cannot reopen '" + _h5path + "' to resume the run (missing or not "
                      "HDF5)");
  _h5 = f;
  for (const auto& fr : frames)
  {
    Frame F{fr.at("t").get<double>(), fr.at("geometry").get<std::string>(), {}};
    for (const auto& fl : fr.at("fields"))
      F.fields.push_back({fl.at("name").get<std::string>(), fl.at("dataset").get<std::string>(),
                          fl.at("node").get<bool>(), fl.at("components").get<int>()});
    if (H5Lexists(f, F.geometry.c_str(), H5P_DEFAULT) <= 0)
      throw OutputError("'" + _h5path + "' has no " + F.geometry + ": it does not belong to "
                        "the checkpoint; cannot resume");
    _frames.push_back(std::move(F));
  }
  // Frames written after the checkpoint are written again.
  for (std::size_t k = _frames.size();; ++k)
  {
    const std::string g = "/frame" + std::to_string(k);
    if (H5Lexists(f, g.c_str(), H5P_DEFAULT) <= 0)
      break;
    if (H5Ldelete(f, g.c_str(), H5P_DEFAULT) < 0)
      throw OutputError("cannot remove " + g + " from '" + _h5path + "'");
  }
  if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0)
    throw OutputError("cannot write '" + _h5path + "' (disk full or I/O error)");
  write_index();
}

void XdmfWriter::check_resumable(const std::string& dir, const std::string& name,
                                 const nlohmann::json& frames, std::size_t num_triangles,
                                 std::size_t num_nodes, int nodes_per_cell)
{
  const std::string h5path = (std::filesystem::path(dir) / (name + ".h5")).string();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (!std::filesystem::exists(h5path))
    throw std::runtime_error("'" + h5path + "' is missing: the stopped run's field frames are gone, "
                      "so it cannot be continued; nothing was changed in '" + dir + "'");
  const hid_t f = H5Fopen(h5path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0)
    throw std::runtime_error("'" + h5path + "' is not a readable HDF5 file (truncated or "
                      "overwritten?), so the run cannot be continued; nothing was changed in '"
                      + dir + "'");
  // Every dataset of the checkpoint's frames, with its shape (issue 36: a frame dataset
  // of another shape was accepted, and fields.h5 no longer matched fields.xdmf).
  std::string missing, wrong;
  auto check = [&](const std::string& ds, hsize_t rows, hsize_t cols)
  {
    if (!missing.empty() || !wrong.empty())
      return;
    const std::string group = ds.substr(0, ds.rfind('/'));
    if ((!group.empty() && H5Lexists(f, group.c_str(), H5P_DEFAULT) <= 0)
        || H5Lexists(f, ds.c_str(), H5P_DEFAULT) <= 0)
    {
      missing = ds;
      return;
    }
    const hid_t d = H5Dopen2(f, ds.c_str(), H5P_DEFAULT);
    const hid_t sp = d < 0 ? -1 : H5Dget_space(d);
    hsize_t dims[2] = {0, 0};
    const int rank = sp < 0 ? -1 : H5Sget_simple_extent_ndims(sp);
    if (rank == 2)
      H5Sget_simple_extent_dims(sp, dims, nullptr);
    if (sp >= 0)
      H5Sclose(sp);
    if (d >= 0)
      H5Dclose(d);
    if (rank != 2 || dims[0] != rows || dims[1] != cols)
      wrong = fmt::format("{} has shape {} where the run writes {} x {}", ds,
                          rank == 2 ? fmt::format("{} x {}", dims[0], dims[1])
                                    : fmt::format("of rank {}", rank),
                          rows, cols);
  };
  check("/topology", num_triangles, hsize_t(nodes_per_cell));
  for (const auto& fr : frames)
  {
    check(fr.at("geometry").get<std::string>(), num_nodes, 3);
    for (const auto& fl : fr.at("fields"))
      check(fl.at("dataset").get<std::string>(),
            fl.at("node").get<bool>() ? num_nodes : num_triangles,
            hsize_t(fl.at("components").get<int>()));
  }
  H5Fclose(f);
  if (!missing.empty())
    throw std::runtime_error("'" + h5path + "' has no " + missing + ": it does not hold the "
                      "checkpoint's frames, so the run cannot be continued; nothing was "
                      "changed in '" + dir + "'");
  if (!wrong.empty())
    throw std::runtime_error("'" + h5path + "': " + wrong + ": it was changed after the "
                      "checkpoint, so the run cannot be continued; nothing was changed in '"
                      + dir + "'");
  // The resume appends to it: another program holding it open (ParaView, h5py: HDF5's
  // file lock) would make that fail after the stopped run's summary and profiles were
  // removed (issue 36).
  const hid_t w = H5Fopen(h5path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (w < 0)
    throw std::runtime_error("'" + h5path + "' cannot be opened for writing: another program "
                      "holds it open (ParaView, h5py or another reader lock the file while "
                      "they read it) or it is read-only; close it and resume again; nothing "
                      "was changed in '" + dir + "'");
  H5Fclose(w);
}

nlohmann::json XdmfWriter::frames_json() const
{
  nlohmann::json a = nlohmann::json::array();
  for (const auto& fr : _frames)
  {
    nlohmann::json f{{"t", fr.t}, {"geometry", fr.geometry}, {"fields", nlohmann::json::array()}};
    for (const auto& fl : fr.fields)
      f["fields"].push_back({{"name", fl.name}, {"dataset", fl.dataset}, {"node", fl.node},
                             {"components", fl.components}});
    a.push_back(f);
  }
  return a;
}

XdmfWriter::~XdmfWriter()
{
  if (_h5 >= 0)
    H5Fclose(static_cast<hid_t>(_h5));
}

std::string XdmfWriter::write_dataset(const std::string& path, std::span<const double> v,
                                      int cols)
{
  hsize_t dims[2] = {v.size() / cols, static_cast<hsize_t>(cols)};
  hid_t space = H5Screate_simple(2, dims, nullptr);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t ds = H5Dcreate2(static_cast<hid_t>(_h5), path.c_str(), H5T_IEEE_F64LE, space, lcpl,
                        H5P_DEFAULT, H5P_DEFAULT);
  if (ds < 0)
    throw OutputError("cannot write dataset " + path + " of '" + _h5path
                      + "' (disk full or I/O error); the frames before it are intact");
  const herr_t w = H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Dclose(ds);
  H5Pclose(lcpl);
  H5Sclose(space);
  if (w < 0 || H5Fflush(static_cast<hid_t>(_h5), H5F_SCOPE_GLOBAL) < 0)
    throw OutputError("cannot write dataset " + path + " of '" + _h5path
                      + "' (disk full or I/O error); the frames before it are intact");
  return path;
}

void XdmfWriter::begin_frame(double t, std::span<const double> x)
{
  // HDF5 does not survive running out of space (its file stays open and crashes the
  // library's shutdown in MPI_Finalize): check the room for the frame before writing.
  // A frame is positions, displacement, load and normal load per node and two
  // tensions per triangle: ~8 (10 nn + 2 nt) bytes of data plus HDF5's metadata.
  const double frame_bytes = 8.0 * (10.0 * _nn + 2.0 * _nt) + 16384;
  struct statvfs fs{};
  if (::statvfs(std::filesystem::path(_h5path).parent_path().c_str(), &fs) == 0)
  {
    const double avail = double(fs.f_bavail) * double(fs.f_frsize);
    const double need = 2 * frame_bytes + 65536;
    if (avail < need)
      throw OutputError(fmt::format(
          "not enough space left for the field frame at t = {:.6g} in '{}': {} bytes free, "
          "{} needed (the frame's ~{} bytes twice over, for HDF5's copies and metadata, "
          "plus 64 KiB for the index, history and summary that follow); the frames before "
          "it are intact",
          t, _h5path, static_cast<long long>(avail), static_cast<long long>(need),
          static_cast<long long>(frame_bytes)));
  }
  std::string g = "/frame" + std::to_string(_frames.size());
  _frames.push_back({t, write_dataset(g + "/position", x, 3), {}});
}

void XdmfWriter::node_field(const std::string& name, std::span<const double> values,
                            int components)
{
  if (values.size() != _nn * components)
    throw std::invalid_argument("XdmfWriter: node field '" + name + "' has wrong size");
  std::string g = "/frame" + std::to_string(_frames.size() - 1);
  _frames.back().fields.push_back(
      {name, write_dataset(g + "/" + name, values, components), true, components});
}

void XdmfWriter::cell_field(const std::string& name, std::span<const double> values,
                            int components)
{
  if (values.size() != _nt * components)
    throw std::invalid_argument("XdmfWriter: cell field '" + name + "' has wrong size");
  std::string g = "/frame" + std::to_string(_frames.size() - 1);
  _frames.back().fields.push_back(
      {name, write_dataset(g + "/" + name, values, components), false, components});
}

void XdmfWriter::end_frame()
{
  if (H5Fflush(static_cast<hid_t>(_h5), H5F_SCOPE_GLOBAL) < 0)
    throw OutputError("cannot write '" + _h5path + "' (disk full or I/O error)");
  write_index();
}

void XdmfWriter::write_index() const
{
  std::ostringstream o;
  o.precision(12);
  o << "<?xml version=\"1.0\"?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"capsule\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& fr : _frames)
  {
    o << "<Grid Name=\"surface\" GridType=\"Uniform\">\n<Time Value=\"" << fr.t << "\"/>\n"
      << "<Topology TopologyType=\"" << mesh::element_with_nodes(std::size_t(_npc)).xdmf_topology
      << "\" NumberOfElements=\"" << _nt << "\">\n"
      << "<DataItem Dimensions=\"" << _nt << " " << _npc
      << "\" NumberType=\"Int\" Format=\"HDF\">"
      << _h5name << ":/topology</DataItem>\n</Topology>\n"
      << "<Geometry GeometryType=\"XYZ\">\n<DataItem Dimensions=\"" << _nn
      << " 3\" Format=\"HDF\">" << _h5name << ":" << fr.geometry
      << "</DataItem>\n</Geometry>\n";
    for (const auto& f : fr.fields)
    {
      std::size_t n = f.node ? _nn : _nt;
      o << "<Attribute Name=\"" << f.name << "\" AttributeType=\""
        << (f.components == 1 ? "Scalar" : "Vector") << "\" Center=\""
        << (f.node ? "Node" : "Cell") << "\">\n<DataItem Dimensions=\"" << n << " "
        << f.components << "\" Format=\"HDF\">" << _h5name << ":" << f.dataset
        << "</DataItem>\n</Attribute>\n";
    }
    o << "</Grid>\n";
  }
  o << "</Grid>\n</Domain>\n</Xdmf>\n";
  write_file_atomically(_xdmf, o.str());
}

} // namespace capsule::io
