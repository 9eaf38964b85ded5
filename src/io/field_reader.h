// Read back one field frame of a run (fields.xdmf / fields.h5 written by XdmfWriter).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace capsule::io
{

/// One frame: its time, node positions (3 per node) and node fields by name.
struct FieldFrame
{
  double t = 0;
  std::vector<double> position;
  std::map<std::string, std::vector<double>> node_fields;
};

/// The frame of DIR/fields.xdmf nearest time @p t (its node fields: displacement, load,
/// normal_load_over_Gs). Throws std::runtime_error naming the file if it cannot be read.
FieldFrame read_field_frame(const std::string& dir, double t);

/// Every frame of DIR/fields.xdmf in time order, node positions only (no node fields).
/// Throws std::runtime_error naming the file if it cannot be read.
std::vector<FieldFrame> read_field_positions(const std::string& dir);

} // namespace capsule::io
