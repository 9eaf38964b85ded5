// `capsule run`: composes the flow, the wall, the fluid, the time integrator and the
// output for one capsule (Eq. 1, 14, 15, 22-24).
#pragma once

#include "io/scene.h"

#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>

namespace capsule::driver
{

/// Exit codes of `capsule run`.
enum ExitCode : int
{
  ok = 0,
  bad_input = 1,
  unstable = 3,
  output_error = 4, ///< a write failed (full disk, I/O error); earlier files intact
  interrupted_by_sigint = 130,  ///< 128 + SIGINT: stopped after the current step
  interrupted_by_sigterm = 143, ///< 128 + SIGTERM
};

/// Run @p scene, writing history.csv, summary.json, fields.xdmf/.h5 and profiles into
/// @p out_dir (created). Everything the run needs is validated before the directory is
/// created. Prints the result to @p log. Returns ExitCode::unstable (keeping the last
/// good output) if the run blows up. SIGINT or SIGTERM stop the run after the current
/// step (on every MPI rank at the same step): the final frame, profiles and a summary
/// with status "interrupted" are written and 128 + the signal is returned.
/// With @p resume, continues the run from the checkpoint in out_dir/checkpoint (written
/// every output.checkpoint_interval / output.checkpoint_minutes and on a stop signal),
/// bit for bit as if it had not stopped; a checkpoint of another scene, mesh, build or
/// rank count is refused (io::CheckpointError, naming what differs). A completed run
/// removes its checkpoint.
/// Why a run stopped early (unstable, output error) goes to @p err (default: std::cerr
/// on rank 0), everything else to @p log. A second SIGINT or SIGTERM during a step
/// stops at once (exit 128 + the signal), keeping the last checkpoint.
/// Throws on bad input (mesh, law, parameters); io::OutputError if the output cannot be
/// started (full disk).
int run_capsule(const io::Scene& scene, const std::string& out_dir, std::ostream& log,
                bool progress = true, bool resume = false, std::ostream* err = nullptr);

/// What a run gives its caller: the exit code and the summary (the values of
/// summary.json, rank 0's on every rank), so that a caller (the planner's pilots) reads
/// results as values, not back from a file.
struct RunResult
{
  int exit_code = 0;
  nlohmann::json summary;
};

/// run_capsule, returning the summary with the exit code (collective under MPI).
RunResult run_capsule_result(const io::Scene& scene, const std::string& out_dir,
                             std::ostream& log, bool progress = true, bool resume = false,
                             std::ostream* err = nullptr);

} // namespace capsule::driver
