// The files of a finished run directory read back by the analysis commands
// (`capsule wrinkles`, `capsule motion`): summary.json and history.csv.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace capsule::analysis
{

/// DIR/summary.json as a JSON object. Throws std::runtime_error naming the file if it is
/// missing or is not a JSON object.
nlohmann::json read_run_summary(const std::string& dir);

/// The rows of a history.csv at @p path, by column name (a last row cut short is
/// skipped). Throws std::runtime_error naming the file if it is missing or has no rows.
std::vector<std::map<std::string, double>> read_history(const std::string& path);

} // namespace capsule::analysis
