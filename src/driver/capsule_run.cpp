#include "driver/capsule_run.h"

#include "driver/cost_model.h"
#include "wall/wall_kinds.h"
#include "driver/run_checks.h"
#include "driver/run_identity.h"
#include "time/integrator_factory.h"
#include "driver/run_report.h"
#include "driver/run_setup.h"
#include "driver/run_state.h"
#include "driver/time_loop.h"
#include "geometry/inertia_ellipsoid.h"
#include "io/checkpoint.h"
#include "io/output.h"
#include "io/output_monitor.h"
#include "mesh/element.h"
#include "mesh/initial_shape.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <mpi.h>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <unistd.h>

namespace capsule::driver
{
namespace
{
using clock = std::chrono::steady_clock;
double seconds_since(clock::time_point t0)
{
  return std::chrono::duration<double>(clock::now() - t0).count();
}

/// The run's first lines: mesh, wall, flow, time step (and why), and a warning before a
/// large run spends its cost.
void print_run_header(const RunSetup& s, std::ostream& out)
{
  const io::Scene& sc = s.sc;
  const mesh::SurfaceMesh& m = s.m;
  const wall::WallModel& wall = *s.wall;
  const auto& flow = s.flow;
  const auto& wp = s.wp;
  const double dx = s.dx, ell = s.ell, dt = s.step.dt, dt19 = s.step.dt19;
  const double rho0 = s.step.rho0, rho_hooke = s.step.rho_hooke;
  const std::size_t nn = s.num_nodes(), nsteps = s.step.nsteps;
  const bool adaptive = s.adaptive(), controlled = time::integrator_kind(sc.scheme).error_controlled;
  if (adaptive)
    out << fmt::format("capsule: {} ({} triangles, {} nodes, dx/ell = {:.4f}), {}, {}, Ca_s = {}, "
                       "{} with time.tolerance = {:.3g}{} (adaptive dt) to t = {}\n",
                       m.source + mesh::element(m.order).label, m.num_triangles(), m.num_nodes(),
                       dx / ell, wall.name(), flow->name(), wp.Ca_s, sc.scheme,
                       s.tolerance.tolerance,
                       s.tolerance.source == "scene"
                           ? std::string()
                           : fmt::format(" (default from the mesh's estimated "
                                         "discretization error {:.2g})", s.tolerance.space_error),
                       sc.t_end);
  else
    out << fmt::format("capsule: {} ({} triangles, {} nodes, dx/ell = {:.4f}), {}, Ca_s = {}, "
                       "dt = {:.4g}, {} steps to t = {}\n",
                       m.source + mesh::element(m.order).label, m.num_triangles(), m.num_nodes(),
                       dx / ell, wall.name(), wp.Ca_s, dt, nsteps, sc.t_end);
  if (s.requested.wall == "auto")
    out << fmt::format("capsule: capsule.wall = auto -> {}: {}\n", s.choice.wall, s.choice.reason);
  if (s.nranks > 1 && wall.name().rfind("shell", 0) == 0)
    out << fmt::format("capsule: {} MPI ranks share the fluid's targets; the shell is {}\n",
                       s.nranks, sc.shell_layout == "distributed"
                                     ? "distributed over them (capsule.shell_layout)"
                                     : "replicated on each (capsule.shell_layout = "
                                       "\"distributed\" partitions it)");
  if (s.fopt.far_field == fluid::FarField::treecode)
    out << fmt::format("capsule: far field: {}; its error on this mesh (256 sampled targets, a "
                       "smooth test load) {:.1e}\n",
                       s.far_field.reason, s.far_field_error);
  if (sc.inflation != 1 || !mesh::is_reference_shape(sc.initial_shape))
  {
    const auto ref = geometry::inertia_ellipsoid(m.x, m.triangles, m.order);
    const auto ini = geometry::inertia_ellipsoid(s.x0, m.triangles, m.order);
    out << fmt::format("capsule: stress-free shape {}, initial shape {}{}{}: initial volume {:.4f}, "
                       "area {:.4f} x the stress-free one (the volume kept by the "
                       "incompressible fluid)\n",
                       m.source, mesh::is_reference_shape(sc.initial_shape) ? "the same"
                                                                            : sc.initial_shape,
                       sc.initial_size == "area" ? " of the same area" : "",
                       sc.inflation != 1 ? fmt::format(" inflated by {:g}", sc.inflation) : "",
                       ini.volume / ref.volume, ini.area / ref.area);
  }
  if (sc.until_steady)
    out << fmt::format("capsule: until steady (stop.steady_tolerance = {:g} over {:g} of flow "
                       "time), at most t = {:g}\n", *sc.steady_tolerance, sc.steady_window,
                       sc.t_end);
  if (!controlled && !sc.dt && dt < dt19)
    out << fmt::format("capsule: dt = {:.4g}: the Eq. 19 default {:.4g} scaled by the "
                       "spectral radii at t = 0, Hooke membrane {:.4g} / this wall {:.4g}\n",
                       dt, dt19, rho_hooke, rho0);

  {
    // The cost before it is spent (issue 20: a run whose one step takes ten minutes
    // said nothing). Seconds per evaluation from the planner's cost model, memory from
    // the measured peak resident size (docs/robustness.md: ~100 MB + 1.1 KB per node
    // for the membrane, 23 KB per node for the shell's director factorization).
    const double spe = predicted_seconds_per_evaluation(sc.wall, mesh::element(m.order).name, nn,
                                                        sc.far_field, sc.far_rule);
    const double evals_per_step = time::integrator_kind(sc.scheme).evaluations_per_step;
    // Per process, times the ranks on this machine (each holds the surface, the fluid's
    // trees and the shell whole; the membrane wall's share is small).
    const double mem_gb = s.ranks_on_node * (100e6 + nn * wall::wall_kind(sc.wall).bytes_per_node) / 1e9;
    const double ram_gb = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE)) / 1e9;
    const double total = adaptive ? NAN : spe * evals_per_step * double(nsteps);
    const bool large = spe > 30 || total > 3600 || mem_gb > 0.5 * ram_gb;
    if (std::isfinite(spe) && large)
      out << fmt::format(
          "capsule: warning: a large run: ~{} per velocity evaluation{} (the planner's cost "
          "model, data/plan_model.json, for {} nodes on this machine), ~{:.2g} GB of memory{} "
          "of {:.3g} GB{}; SIGINT/SIGTERM stop it after the current step, a second signal "
          "at once\n",
          spe < 120 ? fmt::format("{:.3g} s", spe) : fmt::format("{:.3g} min", spe / 60),
          std::isfinite(total) ? fmt::format(", {:.3g} h for the {} steps", total / 3600, nsteps)
                               : std::string(" (RKC: at least 16 steps of several evaluations)"),
          nn, mem_gb,
          s.ranks_on_node > 1 ? fmt::format(" ({} ranks on this machine)", s.ranks_on_node)
                              : std::string(),
          ram_gb,
          mem_gb > ram_gb ? ": more than this machine has, it will swap or be killed" : "");
  }
}

/// The checkpoint in @p dir, checked against this run's @p identity on every rank (any
/// rank's failure stops all). Throws io::CheckpointError.
io::CheckpointData read_checked_checkpoint(const std::string& dir, const nlohmann::json& identity,
                                           int nranks)
{
  io::CheckpointData ck;
  std::string err;
  try
  {
    ck = io::read_checkpoint(dir);
    check_identity(ck.meta.value("identity", nlohmann::json::object()), identity, dir);
  }
  catch (const std::exception& e)
  {
    err = e.what();
  }
  int bad = err.empty() ? 0 : 1;
  if (nranks > 1)
    MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (bad)
    throw io::CheckpointError(err.empty() ? "another MPI rank could not read its part of "
                                            "the checkpoint"
                                          : err);
  return ck;
}
} // namespace

int run_capsule(const io::Scene& scene, const std::string& out_dir, std::ostream& log,
                bool progress, bool resume, std::ostream* err_stream)
{
  return run_capsule_result(scene, out_dir, log, progress, resume, err_stream).exit_code;
}

RunResult run_capsule_result(const io::Scene& scene, const std::string& out_dir,
                             std::ostream& log, bool progress, bool resume,
                             std::ostream* err_stream)
{
  const auto t_start = clock::now();
  // 1. The model (capsule.wall = "auto" resolved), mesh, flow, wall, fluid, integrator
  //    and time step: everything that can fail on input, before any output is written.
  RunSetup s(scene);
  std::ostringstream discard;
  std::ostream& out = s.root() ? log : discard;
  std::ostream& err = !s.root() ? discard : err_stream ? *err_stream : std::cerr;

  // 2. Resume: the checkpoint must come from this scene, mesh, time step and build.
  const nlohmann::json identity = run_identity(s.sc, s.m, s.step.dt, s.nranks, s.x0);
  const io::CheckpointData ck = resume ? read_checked_checkpoint(out_dir, identity, s.nranks)
                                       : io::CheckpointData{};

  // 3. Output: the directory's lock, history, field frames, profiles (rank 0 writes).
  const nlohmann::json ck_output = resume ? ck.meta.at("output") : nlohmann::json();
  io::OutputMonitor monitor(out_dir, s.m, s.wp.G_s, s.sc.fields, s.fields_dt, s.root(),
                            resume ? &ck_output : nullptr, extra_history_columns(s.sc));
  print_run_header(s, out);
  out.flush(); // the first line shows at once in a log file
  OutputGuard guarded;

  // 4. The state at t = 0, or the checkpoint's, bit for bit.
  RunState st;
  st.x = s.x0;
  st.v0.resize(3 * s.num_nodes());
  st.h_next = s.adaptive() ? std::min(s.sc.t_end, 1e-2) : s.step.dt;
  const auto shape0 = geometry::inertia_ellipsoid(st.x, s.capsule_triangles(0), s.m.order);
  auto shape = shape0;
  st.recent = {{st.t, shape.D12, shape.theta}};
  if (resume)
  {
    restore_checkpoint(st, s, ck, out_dir);
    shape = geometry::inertia_ellipsoid(st.x, s.capsule_triangles(0), s.m.order);
    out << fmt::format("capsule: resumed from the checkpoint at t = {:.6g} (step {}) in {}/checkpoint\n",
                       st.t, st.step, out_dir);
  }
  else
    guarded([&] { monitor.history(0.0, shape, extra_history_values(s, st, st.x, shape)); });

  // 5. The time loop (Eq. 15).
  const LoopOutcome o = run_time_loop(s, st, shape, shape0, monitor, guarded, identity, out_dir,
                                      progress, t_start);

  // 6. The final frame (the state at t_end, or the last good state of a run that blew
  //    up) and profiles.
  if (s.sc.fields && monitor.last_frame_time() != st.t)
  {
    try
    {
      if (!st.have_v0)
        s.wall->load(st.x, s.velocity.q);
      const auto tensions = s.wall->principal_tensions();
      if (!o.output_failed)
        guarded([&] { monitor.frame(st.t, st.x, s.velocity.q, tensions, shape); });
    }
    catch (const std::runtime_error& e)
    {
      // The wall state did not survive the failed step: keep the frames written so far.
      out << "capsule: no final field frame (" << e.what() << ")\n";
    }
  }
  if (!o.output_failed)
    guarded([&] { monitor.final_profiles(st.x, shape); });

  // 7. The summary, the end-of-run checks and their warnings.
  const RunSeconds seconds{st.seconds_before_loop, o.loop_seconds, st.seconds_before_run,
                           seconds_since(t_start)};
  bool unsettled = false;
  nlohmann::json j = run_summary(s, st, o, shape, shape0, guarded.error,
                                 resume ? ck.meta.at("step").get<long>() : -1, seconds, unsettled);
  std::vector<std::string> warnings;
  const RunEnd end{s, st, shape, shape0, !o.verdict.failure.empty(), o.output_failed,
                   o.stopped_steady, unsettled};
  if (o.stopped_periodic)
  {
    const PeriodicState p = test_periodic(st.recent, st.t, s.sc);
    j["stopped"] =
        p.tumbling
            ? fmt::format("periodic: tumbling, the long axis turned by pi every {:.4g} "
                          "(spread {:.2g}; {} half turns in the last {:g} of flow time), "
                          "within stop.periodic_tolerance = {:g}", p.theta.period,
                          p.theta.period_spread, p.theta.cycles, s.sc.periodic_window,
                          *s.sc.periodic_tolerance)
            : fmt::format("periodic: Theta oscillated with period {:.4g} (spread {:.2g}) and "
                          "amplitude {:.3g} pi over {} cycles of the last {:g} of flow time, "
                          "within stop.periodic_tolerance = {:g}", p.theta.period,
                          p.theta.period_spread, p.theta.amplitude / M_PI, p.theta.cycles,
                          s.sc.periodic_window, *s.sc.periodic_tolerance);
    j["periodic_motion"] = p.tumbling ? "tumbling" : "oscillating";
    j["periodic_theta_period"] = p.tumbling ? 2 * p.theta.period : p.theta.period;
    j["periodic_theta_mean_over_pi"] = p.theta.mean / M_PI;
    j["periodic_theta_amplitude_over_pi"] = p.theta.amplitude / M_PI;
    j["periodic_cycles"] = p.theta.cycles;
    j["periodic_D12_mean"] = p.d12.mean;
    j["periodic_D12_amplitude"] = p.d12.amplitude;
  }
  else if (o.stopped_steady)
    j["stopped"] = fmt::format("steady: D12 and Theta settled to stop.steady_tolerance = {:g} "
                               "over the last {:g} of flow time", *s.sc.steady_tolerance,
                               s.sc.steady_window);
  check_steadiness(end, j, warnings);
  check_compression(end, j, warnings);
  check_mesh_roughness(end, j, warnings);
  check_law_stability(end, j, warnings);
  check_volume(end, warnings);
  check_wall_gap(end, j, warnings);
  check_pair_gap(end, j, warnings);
  const std::string saddle_message = check_saddle(end, j, warnings);
  j["warnings"] = warnings;
  if (s.root())
    guarded([&]
            { io::write_json_atomically((std::filesystem::path(out_dir) / "summary.json").string(), j); });
  monitor.started(); // also a run that ended before its first step
  // A completed run needs no checkpoint (a stopped or failed one keeps its last).
  if ((j["status"] == "ok" || j["status"] == "not_steady") && guarded.error.empty())
    io::remove_checkpoint(out_dir);
  const bool output_failed = o.output_failed || (!guarded.error.empty() && s.root());
  if (s.nranks > 1)
  {
    // The caller's values are rank 0's, as the file is (timings differ between ranks).
    std::string text = s.root() ? j.dump() : std::string();
    int n = static_cast<int>(text.size());
    MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
    text.resize(std::size_t(n));
    MPI_Bcast(text.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
    if (!s.root())
      j = nlohmann::json::parse(text);
  }

  // 8. What the user is told, and the exit code.
  const int code = report_end(s, st, o, shape, shape0, guarded.error, output_failed, warnings,
                              saddle_message, seconds, out_dir, out, err);
  return {code, std::move(j)};
}

} // namespace capsule::driver
