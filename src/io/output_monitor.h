// What a run writes as it goes: history.csv every accepted step, field frames
// (fields.xdmf/.h5 and profiles/) at the frame times, and the final profiles.
#pragma once

#include "geometry/inertia_ellipsoid.h"
#include "io/directory_lock.h"
#include "io/output.h"
#include "io/xdmf_writer.h"
#include "mesh/surface_mesh.h"

#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

namespace capsule::io
{

/// Output of a run into one directory. Only the writing rank (@p writer) touches files;
/// every rank calls the same methods (the caller computes collective inputs).
class OutputMonitor
{
public:
  /// Creates @p out_dir, takes its lock (an flock on out_dir/.lock, which holds the PID:
  /// a directory holds one run at a time; the kernel frees the lock of a dead process,
  /// io/directory_lock.h), sets aside the files an earlier run wrote there
  /// (history.csv, summary.json, fields.xdmf/.h5, profile_*.csv, profiles/, checkpoint/:
  /// into DIR/.replaced, io/replaced_files.h, deleted by started(), put back if the run
  /// fails or ends before it), creates history.csv and (if @p fields) fields.xdmf on
  /// the writer rank. A failure on the writer rank is raised on every MPI rank (no rank
  /// is left waiting in a collective call). @p G_s scales the normal load and tensions
  /// of the frames; frames every @p fields_interval from t = 0.
  /// With @p resume (the state() of a checkpoint), the directory's files are kept
  /// and continued instead: history.csv cut to the checkpoint's rows, fields.h5 reopened
  /// with the checkpoint's frames, the profiles of later frames and the final files
  /// (summary.json, profile_*.csv) removed - after every check has passed, so that a
  /// refused resume changes nothing. A write that fails at the start (full disk) is
  /// raised as OutputError and leaves no empty file.
  /// @p extra_history_columns: columns of history.csv after the shape's (none: the
  /// header of every earlier run), one value each in history().
  OutputMonitor(const std::string& out_dir, const mesh::SurfaceMesh& reference, double G_s,
                bool fields, double fields_interval, bool writer,
                const nlohmann::json* resume = nullptr,
                const std::vector<std::string>& extra_history_columns = {});
  /// Releases the lock; before started(), puts the earlier run's files back.
  ~OutputMonitor();

  /// The run has started (its first step is done, or it ended with a summary): the
  /// earlier run's files set aside are deleted. Idempotent.
  void started();
  OutputMonitor(const OutputMonitor&) = delete;
  OutputMonitor& operator=(const OutputMonitor&) = delete;

  /// A row of history.csv for the accepted state at time @p t.
  void history(double t, const geometry::ShapeMeasures& shape, std::span<const double> extra = {});

  /// True if a field frame is due at time @p t (fields on, t >= the next frame time).
  bool frame_due(double t) const;
  /// Time of the next field frame (+inf without fields).
  double next_frame_time() const;
  /// Time of the last frame written (-1 before the first).
  double last_frame_time() const { return _last_frame; }

  /// Field frame at time @p t: positions @p x, load @p q (3 per node), principal tensions
  /// (2 per triangle), and the sections of the shape through its centroid into
  /// profiles/profile_{xy,yz}_tT.csv. Advances the next frame time.
  void frame(double t, std::span<const double> x, std::span<const double> q,
             std::span<const double> tensions, const geometry::ShapeMeasures& shape);

  /// What a resumed run needs to continue the files (writer rank; history.csv is
  /// fsync'ed first so that its recorded size is on disk). Throws OutputError.
  nlohmann::json state();

  /// profile_xy.csv and profile_yz.csv of the final shape.
  void final_profiles(std::span<const double> x, const geometry::ShapeMeasures& shape);

private:
  void profiles(const std::string& dir, const std::string& suffix, std::span<const double> x,
                const geometry::ShapeMeasures& shape) const;

  void open_outputs(const nlohmann::json* resume);
  /// Throws std::runtime_error unless the directory's files can continue the checkpoint
  /// @p resume (history.csv long enough, fields.h5 holding its frames); reads only.
  void check_resumable(const nlohmann::json& resume) const;
  /// After a failed start of a new run: the writers closed, the files they created
  /// (history.csv, fields.xdmf/.h5) removed, the earlier run's put back.
  void discard_new_files();

  std::string _dir;
  DirectoryLock _lock;
  const mesh::SurfaceMesh& _m;
  /// Flat triangles for node normals and sections: the mesh's, or the four flat
  /// triangles of each curved six-node one.
  std::vector<std::int32_t> _flat;
  double _G_s;
  bool _fields, _writer;
  bool _set_aside = false; ///< the earlier run's files are in DIR/.replaced
  bool _started = false;
  double _interval, _next = 0, _last_frame = -1;
  std::unique_ptr<HistoryWriter> _history;
  std::vector<std::string> _extra_history_columns;
  std::unique_ptr<XdmfWriter> _xdmf;
};

} // namespace capsule::io
