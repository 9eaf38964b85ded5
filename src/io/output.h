// Run outputs: history.csv (one row per step) and summary.json.
#pragma once

#include "geometry/inertia_ellipsoid.h"

#include <fstream>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace capsule::io
{

/// history.csv with header t,D12,theta_over_pi,L1,L2,L3,volume,area, flushed per row
/// so that a run that stops keeps every good row.
class HistoryWriter
{
public:
  /// Create (truncate) @p path and write the header.
  explicit HistoryWriter(const std::string& path);
  /// Append the row of time @p t.
  void write(double t, const geometry::ShapeMeasures& s);

private:
  std::ofstream _f;
};

/// Write @p j to @p path atomically (temporary file, then rename).
void write_json_atomically(const std::string& path, const nlohmann::json& j);

} // namespace capsule::io
