// `capsule wrinkles DIR`: the wrinkle analysis of Sec. IV D over a run's frames.
#pragma once

#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace capsule::analysis
{

/// Analyse the yz profiles of the run in @p dir at the frame times nearest @p times
/// (the paper pools gamma_dot t = 3, 3.5, 4, 4.5), with the window |s| <= @p window ell
/// (1.28 in the paper) and the noise floor of the run's own t = 0 section (the mesh's
/// faceting). Returns the report (also written to DIR/wrinkles.json) and prints a table
/// to @p out. Throws std::runtime_error naming the file or time that is missing.
nlohmann::json report_wrinkles(const std::string& dir, const std::vector<double>& times,
                               double window, std::ostream& out);

} // namespace capsule::analysis
