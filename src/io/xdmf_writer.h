// Time series of surface fields for ParaView: XDMF 3 index + HDF5 data, deformed
// geometry in every frame (no "Warp By Vector" needed).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

namespace capsule::io
{

/// Writes DIR/NAME.xdmf and DIR/NAME.h5. The .xdmf index is rewritten (atomically)
/// after each frame, so the file is valid even if the run stops; every HDF5 write is
/// checked and flushed, a failure throws OutputError.
class XdmfWriter
{
public:
  /// @p triangles: @p nodes_per_cell node indices per triangle (written once): 3
  /// (XDMF "Triangle") or 6 (curved "Triangle_6", node order v0, v1, v2, m01, m12, m20).
  XdmfWriter(const std::string& dir, const std::string& name,
             std::span<const std::int32_t> triangles, std::size_t num_nodes,
             int nodes_per_cell = 3);
  /// Reopen DIR/NAME.h5 of a resumed run with the frames @p frames (frames_json() of
  /// the checkpoint): later frames are unlinked and the index rewritten.
  XdmfWriter(const std::string& dir, const std::string& name, std::size_t num_triangles,
             std::size_t num_nodes, const nlohmann::json& frames, int nodes_per_cell = 3);
  ~XdmfWriter();
  /// Throws std::runtime_error (a refused resume: bad input, not a failed write) unless
  /// DIR/NAME.h5 opens, holds every dataset of the frames @p frames (frames_json() of a
  /// checkpoint) and the topology with the shapes the run writes (@p num_triangles cells
  /// of @p nodes_per_cell nodes, @p num_nodes nodes), and can be opened for writing (no
  /// other program holds it locked). Changes nothing: a resume checks this before it
  /// changes any file.
  static void check_resumable(const std::string& dir, const std::string& name,
                              const nlohmann::json& frames, std::size_t num_triangles,
                              std::size_t num_nodes, int nodes_per_cell);
  /// The frames written so far (times and dataset paths), for a checkpoint.
  nlohmann::json frames_json() const;
  XdmfWriter(const XdmfWriter&) = delete;
  XdmfWriter& operator=(const XdmfWriter&) = delete;

  /// Start frame at time @p t with node positions @p x (3 per node).
  void begin_frame(double t, std::span<const double> x);
  /// Node field with @p components values per node.
  void node_field(const std::string& name, std::span<const double> values, int components);
  /// Cell field with @p components values per triangle.
  void cell_field(const std::string& name, std::span<const double> values, int components);
  /// Finish the frame and rewrite the index.
  void end_frame();

private:
  struct Field
  {
    std::string name, dataset;
    bool node;
    int components;
  };
  struct Frame
  {
    double t;
    std::string geometry;
    std::vector<Field> fields;
  };
  std::string write_dataset(const std::string& path, std::span<const double> v, int cols);
  void write_index() const;

  std::string _xdmf, _h5name, _h5path;
  long long _h5 = -1;
  std::size_t _nn, _nt;
  int _npc = 3; // nodes per cell
  std::vector<Frame> _frames;
};

} // namespace capsule::io
