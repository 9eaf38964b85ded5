// The end of a run: summary.json's values and what the user is told (the result line,
// the warnings, or why the run stopped and what to try), with the exit code.
#pragma once

#include "driver/run_setup.h"
#include "driver/run_state.h"
#include "driver/time_loop.h"
#include "geometry/inertia_ellipsoid.h"

#include <nlohmann/json.hpp>
#include <ostream>
#include <span>
#include <string>
#include <vector>

namespace capsule::driver
{

/// The columns history.csv has after the shape's: the centroid (cx, cy, cz, in ell) when
/// the capsule is placed (capsule.position), bounded (boundary.type) or paired, the
/// smallest node height over the plane wall (gap, in ell), the second capsule's shape
/// columns (D12_2, ..., cz_2) and the smallest node distance between the two (pair_gap);
/// none otherwise (every earlier run's header).
std::vector<std::string> extra_history_columns(const io::Scene& sc);

/// The smallest distance between a node of the first capsule and one of the second
/// (capsule.pair) at positions @p x.
double pair_gap(const RunSetup& s, std::span<const double> x);

/// The values of extra_history_columns() at positions @p x with shape @p shape; with a
/// plane wall (a pair) also lowers @p st's min_wall_gap (min_pair_gap) to the gap at @p x.
std::vector<double> extra_history_values(const RunSetup& s, RunState& st, std::span<const double> x,
                                         const geometry::ShapeMeasures& shape);

/// Seconds of the time loop and of the whole run: the parts before a resume and this one.
struct RunSeconds
{
  double loop_before = 0, loop_part = 0, run_before = 0, run_part = 0;
};

/// summary.json's values (status, results at the final time, settings, model, costs,
/// the wall's and the integrator's statistics), without the warnings. @p unsettled is
/// set when a run until steady reached time.t_max unsettled (status "not_steady").
/// @p resumed_from_step: the checkpoint's step, or -1.
nlohmann::json run_summary(const RunSetup& s, const RunState& st, const LoopOutcome& o,
                           const geometry::ShapeMeasures& shape,
                           const geometry::ShapeMeasures& shape0, const std::string& output_error,
                           long resumed_from_step, const RunSeconds& seconds, bool& unsettled);

/// Tell how the run ended and return its exit code: an output error (exit 4) or a
/// failure (exit 3: a slow volume drift, or an instability with the step or tolerance to
/// try, or the saddle that explains it) on @p err; an interruption (130/143) or the
/// warnings and the result line (0) on @p out.
int report_end(const RunSetup& s, const RunState& st, const LoopOutcome& o,
               const geometry::ShapeMeasures& shape, const geometry::ShapeMeasures& shape0,
               const std::string& output_error, bool output_failed,
               const std::vector<std::string>& warnings, const std::string& saddle_message,
               const RunSeconds& seconds, const std::string& out_dir, std::ostream& out,
               std::ostream& err);

} // namespace capsule::driver
