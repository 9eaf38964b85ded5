// The state of a run between two steps, and its checkpoint: every key written once.
#pragma once

#include "driver/law_stability_watch.h"

#include "driver/run_setup.h"
#include "io/checkpoint.h"

#include <array>
#include <deque>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace capsule::driver
{

/// What the time loop carries from one step to the next (besides the integrator's, the
/// wall's and the output's own state, which they checkpoint themselves).
struct RunState
{
  std::vector<double> x;  ///< node positions at t
  std::vector<double> v0; ///< f(x), valid if have_v0 (the last step's end velocity)
  double t = 0;
  std::size_t step = 0;
  double h_next = 0;      ///< the next step size (adaptive) or dt
  bool have_v0 = false;
  /// Flow time of the first accepted step whose wall solve ended on a saddle of the
  /// shell's director energy (negative pivots of its condensed Hessian); -1: none.
  double first_saddle_t = -1;
  /// The smallest node height over the plane wall (boundary.type = "plane") at t = 0 and
  /// the accepted steps, in the run's length units; -1: no wall.
  double min_wall_gap = -1;
  /// The smallest node distance between the two capsules of capsule.pair at t = 0 and the
  /// accepted steps, in the run's length units; -1: one capsule.
  double min_pair_gap = -1;
  /// Where the wall's stretches left the law's strongly elliptic range (membrane walls,
  /// driver/law_stability_watch.h).
  LawStabilityRecord law_stability;
  /// The recent (t, D12, Theta) for the steady-state test and the final "is it steady"
  /// check: the last max(1, stop.steady_window) of flow time.
  std::deque<std::array<double, 3>> recent;
  /// Seconds of the time loop and of the whole run in the parts before a resume.
  double seconds_before_loop = 0, seconds_before_run = 0;
};

/// The checkpoint of @p st after its step: the run's identity, the scene file and
/// --set values (for `capsule resume`), the state, the velocity's load and counters,
/// the integrator's and the wall's state, @p output (the monitor's state) and the
/// seconds so far (@p seconds_loop, @p seconds_run, cumulative over resumed parts).
io::CheckpointData make_checkpoint(const RunState& st, RunSetup& s, const nlohmann::json& identity,
                                   nlohmann::json output, double seconds_loop, double seconds_run);

/// Restore @p st, the velocity's load and counters, the integrator and the wall from @p ck
/// (read from @p dir), bit for bit. Throws io::CheckpointError if an array is missing or
/// has the wrong size.
void restore_checkpoint(RunState& st, RunSetup& s, const io::CheckpointData& ck,
                        const std::string& dir);

} // namespace capsule::driver
