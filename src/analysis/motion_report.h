// `capsule motion DIR`: the motion of a run's capsule in shear (analysis/motion.h) from
// its history.csv (the body's inclination and D12) and field frames (a marker node).
#pragma once

#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>

namespace capsule::analysis
{

/// Analyse the run in @p dir over flow times from @p t_from (negative: the second half of
/// the run) to its end: the inclination's and D12's oscillation, the net turn of the long
/// axis, the tank-treading period of the marker node (the node nearest the +x axis in the
/// first frame), and the motion they make; Theta steady within @p tolerance_over_pi (in
/// units of pi; D12 within the same number). Returns the report (also written to
/// DIR/motion.json) and prints it to @p out. Throws std::runtime_error naming the file or
/// value at fault (a run in another flow than simple shear, a window without samples).
nlohmann::json report_motion(const std::string& dir, double t_from, double tolerance_over_pi,
                             std::ostream& out);

} // namespace capsule::analysis
