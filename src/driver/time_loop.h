// The time loop of Eq. 15: steps of the integrator, the run checks after each, output
// (history, field frames), checkpoints, and the stops (t_end, steady, signals, failed
// writes, run-away).
#pragma once

#include "driver/run_checks.h"
#include "driver/run_setup.h"
#include "driver/run_state.h"
#include "geometry/inertia_ellipsoid.h"
#include "io/output_monitor.h"

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

namespace capsule::driver
{

/// Runs a write and keeps the first io::OutputError instead of throwing it: a failed
/// write stops the run after the step, on every rank, and the files written before stay.
struct OutputGuard
{
  std::string error; ///< the first failed write's message ("" if none)
  template <class Write>
  void operator()(Write&& write)
  {
    try
    {
      write();
    }
    catch (const io::OutputError& e)
    {
      if (error.empty())
        error = e.what();
    }
  }
};

/// How the loop ended.
struct LoopOutcome
{
  StepVerdict verdict;        ///< a refused step (failure "" if none)
  int stop_signal = 0;        ///< SIGINT/SIGTERM received (0: none)
  bool output_failed = false; ///< a write failed (every rank agrees)
  bool stopped_steady = false;
  bool stopped_periodic = false; ///< the periodic stop ended it (stopped_steady is set too)
  long checkpoints_written = 0;
  double loop_seconds = 0;    ///< of this part of the run
};

/// Advance @p st to t_end (or until a stop) with @p s's integrator and velocity; the
/// shape of the last accepted state is kept in @p shape (@p shape0 at t = 0). Writes a
/// history row each step and field frames when due (through @p guard), checkpoints every
/// output.checkpoint_interval of flow time, output.checkpoint_minutes of wall-clock time
/// and on a stop signal (@p identity, and @p t_start for the run's seconds). The first
/// SIGINT/SIGTERM stops after the current step (every rank at the same step); a second
/// one ends the process at once with 128 + the signal.
LoopOutcome run_time_loop(RunSetup& s, RunState& st, geometry::ShapeMeasures& shape,
                          const geometry::ShapeMeasures& shape0, io::OutputMonitor& monitor,
                          OutputGuard& guard, const nlohmann::json& identity,
                          const std::string& out_dir, bool progress,
                          std::chrono::steady_clock::time_point t_start);

} // namespace capsule::driver
