// Run outputs: history.csv (one row per step), summary.json, atomic file writes.
#pragma once

#include "geometry/inertia_ellipsoid.h"

#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <span>
#include <string>
#include <vector>

namespace capsule::io
{

/// A write that failed (full disk, I/O error, file size limit): the message names the
/// file and the system's reason. Files written before stay intact.
class OutputError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// history.csv with header t,D12,theta_over_pi,L1,L2,L3,volume,area. Each row is one
/// write(2); a row that cannot be written whole is cut off again (ftruncate), so the
/// file always ends with a complete row. Throws OutputError.
class HistoryWriter
{
public:
  /// Create (truncate) @p path and write the header, with @p extra_columns after the
  /// shape's (none: the header of every earlier run).
  explicit HistoryWriter(const std::string& path,
                         const std::vector<std::string>& extra_columns = {});
  /// Reopen @p path of a resumed run, cut to its first @p size bytes (the rows up to
  /// the checkpoint), and append from there. Throws OutputError if it is shorter.
  HistoryWriter(const std::string& path, long long size,
                const std::vector<std::string>& extra_columns = {});
  ~HistoryWriter();
  HistoryWriter(const HistoryWriter&) = delete;
  HistoryWriter& operator=(const HistoryWriter&) = delete;
  /// Append the row of time @p t, with one value of @p extra per extra column.
  void write(double t, const geometry::ShapeMeasures& s, std::span<const double> extra = {});
  /// Bytes of complete rows written.
  long long size() const { return _size; }
  /// fsync the file (before a checkpoint records its size). Throws OutputError.
  void sync();

private:
  void append(const std::string& text);
  std::string _path;
  int _fd = -1;
  long long _size = 0; // bytes of complete rows
  std::size_t _extra = 0;
};

/// Write @p text to @p path atomically: a temporary file written and fsync'ed, then
/// renamed over @p path, so @p path is either the old file or the whole new one.
/// Throws OutputError (the temporary file is removed).
void write_file_atomically(const std::string& path, const std::string& text);

/// write_file_atomically of @p j (2-space indented JSON).
void write_json_atomically(const std::string& path, const nlohmann::json& j);

} // namespace capsule::io
