#include "driver/run_report.h"

#include "fluid/plane_wall.h"
#include "fluid/point_dipole.h"


#include "driver/capsule_run.h"
#include "mesh/element.h"
#include "mesh/initial_shape.h"
#include "time/integrator_factory.h"
#include "time/time_step.h"

#include <cmath>
#include <csignal>
#include <fmt/format.h>
#include <omp.h>
#include <sys/resource.h>

namespace capsule::driver
{

namespace
{
bool reports_centroid(const io::Scene& sc)
{
  return sc.boundary != "none" || sc.pair || sc.position != std::array<double, 3>{0, 0, 0};
}
} // namespace

double pair_gap(const RunSetup& s, std::span<const double> x)
{
  // Every node pair of the two capsules, pruned by the second capsule's bounding box
  // grown by the best distance so far: O(N^2) at worst, ~10 ms at 2 x 2562 nodes.
  const std::size_t n = s.base.num_nodes();
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t j = n; j < 2 * n; ++j)
    for (int d = 0; d < 3; ++d)
      lo[d] = std::min(lo[d], x[3 * j + d]), hi[d] = std::max(hi[d], x[3 * j + d]);
  double best2 = INFINITY;
  for (std::size_t i = 0; i < n; ++i)
  {
    double box2 = 0;
    for (int d = 0; d < 3; ++d)
    {
      const double o = std::max({lo[d] - x[3 * i + d], x[3 * i + d] - hi[d], 0.0});
      box2 += o * o;
    }
    if (box2 >= best2)
      continue;
    for (std::size_t j = n; j < 2 * n; ++j)
    {
      const double dx = x[3 * i] - x[3 * j], dy = x[3 * i + 1] - x[3 * j + 1],
                   dz = x[3 * i + 2] - x[3 * j + 2];
      best2 = std::min(best2, dx * dx + dy * dy + dz * dz);
    }
  }
  return std::sqrt(best2);
}

std::vector<std::string> extra_history_columns(const io::Scene& sc)
{
  std::vector<std::string> c;
  if (reports_centroid(sc))
    c = {"cx", "cy", "cz"};
  if (sc.boundary == "plane")
    c.push_back("gap");
  if (sc.pair)
  {
    for (const char* k : {"D12", "theta_over_pi", "L1", "L2", "L3", "volume", "cx", "cy", "cz"})
      c.push_back(std::string(k) + "_2");
    c.push_back("pair_gap");
  }
  return c;
}

std::vector<double> extra_history_values(const RunSetup& s, RunState& st, std::span<const double> x,
                                         const geometry::ShapeMeasures& shape)
{
  std::vector<double> v;
  if (reports_centroid(s.sc))
    v = {shape.centroid[0] / s.ell, shape.centroid[1] / s.ell, shape.centroid[2] / s.ell};
  if (s.plane_wall)
  {
    const double gap = fluid::distance_to_wall(x, *s.plane_wall);
    st.min_wall_gap = st.min_wall_gap < 0 ? gap : std::min(st.min_wall_gap, gap);
    v.push_back(gap / s.ell);
  }
  if (s.sc.pair)
  {
    // The second capsule's shape measures, as the first's columns (lengths in ell, the
    // volume as it is).
    const auto b = geometry::inertia_ellipsoid(x, s.capsule_triangles(1), s.m.order);
    for (double value : {b.D12, b.theta / M_PI, b.L1 / s.ell, b.L2 / s.ell, b.L3 / s.ell, b.volume,
                         b.centroid[0] / s.ell, b.centroid[1] / s.ell, b.centroid[2] / s.ell})
      v.push_back(value);
    const double gap = pair_gap(s, x);
    st.min_pair_gap = st.min_pair_gap < 0 ? gap : std::min(st.min_pair_gap, gap);
    v.push_back(gap / s.ell);
  }
  return v;
}

nlohmann::json run_summary(const RunSetup& s, const RunState& st, const LoopOutcome& o,
                           const geometry::ShapeMeasures& shape,
                           const geometry::ShapeMeasures& shape0, const std::string& output_error,
                           long resumed_from_step, const RunSeconds& seconds, bool& unsettled)
{
  const io::Scene& sc = s.sc;
  const mesh::SurfaceMesh& m = s.m;
  const std::vector<double>& x = st.x;
  const double t = st.t;
  const double ell = s.ell;
  const double dx = s.dx;
  const std::size_t step = st.step;
  const std::size_t nn = s.num_nodes();
  const bool adaptive = s.adaptive();
  const bool root = s.root();
  const double dt = s.step.dt;
  const double rho0 = s.step.rho0;
  const double rho_hooke = s.step.rho_hooke;
  const double dt19 = s.step.dt19;
  const std::string& dt_source = s.step.source;
  const std::string& failure = o.verdict.failure;
  const bool drift = o.verdict.drift;
  const bool stopped_steady = o.stopped_steady;
  const int stop_signal = o.stop_signal;
  const auto& integrator = s.integrator;
  const CapsuleVelocity& velocity = s.velocity;
  const auto& flow = s.flow;
  const wall::WallModel& wall = *s.wall;
  const wall::WallParameters& wp = s.wp;
  const double wall_seconds = seconds.run_before + seconds.run_part;
  const double wall_seconds_part = seconds.run_part;
  const double t_loop = seconds.loop_before + seconds.loop_part, t_loop_part = seconds.loop_part;
  const double work = velocity.t_wall + velocity.t_fluid;
  nlohmann::json j;
  // A run "until steady" that reached time.t_max unsettled did not do what was asked
  // (issue 20: it said ok).
  unsettled = sc.until_steady && !stopped_steady && failure.empty()
                         && !o.output_failed && !stop_signal;
  j["status"] = !failure.empty() ? (drift ? "volume_drift" : "unstable")
                : o.output_failed   ? "output_error"
                : stop_signal     ? "interrupted"
                : unsettled       ? "not_steady"
                                  : "ok";
  if (o.output_failed && root)
    j["message"] = output_error;
  if (stop_signal)
    j["signal"] = stop_signal == SIGINT ? "SIGINT" : "SIGTERM";
  if (resumed_from_step >= 0)
    j["resumed_from_step"] = resumed_from_step;
  j["checkpoints_written"] = o.checkpoints_written;
  if (!failure.empty())
    j["message"] = failure;
  j["t"] = t;
  j["t_end"] = sc.t_end;
  j["D12"] = shape.D12;
  j["theta_over_pi"] = shape.theta / M_PI;
  j["L1"] = shape.L1 / ell;
  j["L2"] = shape.L2 / ell;
  j["L3"] = shape.L3 / ell;
  {
    // The front-tracking papers' deformation measure (e.g. Huet & Wachs 2023):
    // D_r = (r_max - r_min) / (r_max + r_min) from the largest and smallest node
    // distances to the centroid; ~D12 for an ellipsoid, larger for pointed shapes.
    double rmin = INFINITY, rmax = 0;
    for (std::size_t i = 0; i < s.base.num_nodes(); ++i) // the first capsule's nodes
    {
      const double r = std::hypot(x[3 * i] - shape.centroid[0], x[3 * i + 1] - shape.centroid[1],
                                  x[3 * i + 2] - shape.centroid[2]);
      rmin = std::min(rmin, r), rmax = std::max(rmax, r);
    }
    j["D_radii"] = (rmax - rmin) / (rmax + rmin);
  }
  if (sc.pair)
  {
    // The second capsule (the first's are the keys above), and both capsules' load
    // dipoles at the last evaluation with the velocity each induces at the other's
    // centroid in unbounded fluid (fluid::point_dipole_velocity: the far-field theory of
    // their interaction), in ell rate.
    const auto b = geometry::inertia_ellipsoid(x, s.capsule_triangles(1), m.order);
    j["capsules"] = 2;
    j["capsule_2"] = {{"D12", b.D12}, {"theta_over_pi", b.theta / M_PI}, {"L1", b.L1 / ell},
                      {"L2", b.L2 / ell}, {"L3", b.L3 / ell},
                      {"volume_rel_change", b.volume / shape0.volume - 1},
                      {"centroid", {b.centroid[0] / ell, b.centroid[1] / ell, b.centroid[2] / ell}}};
    const auto& xl = velocity.last_positions();
    if (xl.size() == velocity.q.size() && !xl.empty())
    {
      numerics::Vec3 c[2];
      std::array<double, 9> D[2];
      for (int k = 0; k < 2; ++k)
      {
        const auto ck = geometry::inertia_ellipsoid(xl, s.capsule_triangles(k), m.order).centroid;
        c[k] = {ck[0], ck[1], ck[2]};
        D[k] = fluid::load_first_moment(xl, s.capsule_triangles(k), velocity.q, c[k]);
      }
      const auto u12 = fluid::point_dipole_velocity(D[0], c[0], c[1], s.mu);
      const auto u21 = fluid::point_dipole_velocity(D[1], c[1], c[0], s.mu);
      j["interaction_point_dipole"] = {{u21[0] / ell, u21[1] / ell, u21[2] / ell},
                                       {u12[0] / ell, u12[1] / ell, u12[2] / ell}};
    }
  }
  if (sc.contact_range)
  {
    j["contact_range"] = *sc.contact_range;
    j["contact_strength"] = sc.contact_strength;
    j["contact_pairs_max"] = velocity.contact_pairs_max;
  }
  if (sc.boundary == "plane" || sc.pair || sc.position != std::array<double, 3>{0, 0, 0})
  {
    j["centroid"] = {shape.centroid[0] / ell, shape.centroid[1] / ell, shape.centroid[2] / ell};
    if (sc.boundary == "plane")
    {
      // Blake's image (fluid/plane_wall.h): the smallest node height over y = 0 at the
      // end (history.csv's gap column has it at every step).
      j["boundary"] = "plane";
      j["boundary_gap"] = fluid::distance_to_wall(x, *s.plane_wall) / ell;
      // The load's first moment at the last evaluation (its positions and load), in
      // mu rate ell^3 (row j: the load's component, column k: the arm's), and the
      // migration the wall's image of that point dipole predicts far from the wall
      // (fluid::point_dipole_image_velocity), against which history.csv's cy(t) can be
      // read.
      const auto& xl = velocity.last_positions();
      if (xl.size() == velocity.q.size() && !xl.empty())
      {
        const auto c = geometry::inertia_ellipsoid(xl, s.capsule_triangles(0), m.order).centroid;
        const auto D = fluid::load_first_moment(xl, s.capsule_triangles(0), velocity.q, c);
        nlohmann::json Dj = nlohmann::json::array();
        for (int r = 0; r < 3; ++r)
          Dj.push_back({D[3 * r] / (ell * ell * ell), D[3 * r + 1] / (ell * ell * ell),
                        D[3 * r + 2] / (ell * ell * ell)});
        j["load_first_moment"] = Dj;
        j["lift_point_dipole"] = fluid::point_dipole_image_velocity(D, c, s.mu, *s.plane_wall)[1] / ell;
      }
    }
  }
  j["steps"] = step;
  if (!adaptive)
  {
    j["dt"] = dt;
    j["dt_source"] = dt_source;
  }
  else
    j["dt_mean"] = step ? t / double(step) : 0.0;
  if (rho0 > 0)
  {
    j["spectral_radius_t0"] = rho0;
    j["spectral_radius_t0_hooke"] = rho_hooke;
    j["dt_eq19"] = dt19;
  }
  j["scheme"] = sc.scheme;
  j["scheme_order"] = integrator->order();
  if (adaptive)
  {
    j["tolerance"] = s.tolerance.tolerance;
    j["tolerance_source"] = s.tolerance.source;
  }
  for (const auto& [k, v] : integrator->statistics())
    j[k] = v;
  if (s.linearization)
  {
    // The linearized velocity J w = L w + M K w of the Krylov solves (issue 37).
    j["jacobian_applications"] = s.linearization->applications;
    j["jacobian_seconds_tangent"] = s.linearization->t_tangent;
    j["jacobian_seconds_fluid"] = s.linearization->t_fluid;
    j["jacobian_fluid"] = s.linearization->use_operator ? "operator" : "kernel";
    j["jacobian_operator_builds"] = s.linearization->operator_builds;
    j["jacobian_operator_seconds"] = s.linearization->t_operator;
    j["preconditioner_seconds"] = s.linearization->t_preconditioner;
    j["preconditioner_factorizations"] = s.linearization->factorizations;
    j["preconditioner"] = s.linearization->factorizations > 0 ? "local" : "none";
    j["jacobian_tangent"] = s.linearization->finite_difference_tangent() ? "finite differences"
                                                                         : "exact";
  }
  j["evaluations"] = velocity.evaluations;
  j["flow"] = flow->name();
  j["n_elements"] = m.num_triangles();
  j["n_nodes"] = nn;
  j["mesh"] = m.source;
  if (s.sc.inflation != 1 || !mesh::is_reference_shape(s.sc.initial_shape))
  {
    j["inflation"] = s.sc.inflation;
    j["initial_shape"] = mesh::is_reference_shape(s.sc.initial_shape) ? "reference"
                                                                       : s.sc.initial_shape;
    j["initial_size"] = s.sc.initial_size;
  }
  j["radius"] = ell;
  j["dx_over_ell"] = dx / ell;
  j["element"] = mesh::element(m.order).name;
  {
    // The far field's summation (fluid.far_field) and, for the treecode, its error
    // measured on this mesh against the direct sum.
    const auto& ff = s.far_field;
    j["far_field"] = {{"method", fluid::to_string(ff.method)}, {"requested", s.sc.far_field},
                      {"reason", ff.reason},
                      {"estimated_discretization_error", ff.discretization_error}};
    j["correction_blend"] = s.fopt.correction_blend;
    if (ff.method == fluid::FarField::treecode)
    {
      j["far_field"]["degree"] = ff.degree;
      j["far_field"]["theta"] = ff.theta;
      j["far_field"]["expected_error"] = ff.expected_error;
      j["far_field"]["sampled_error"] = s.far_field_error;
    }
  }
  j["wall"] = sc.wall;
  if (s.requested.wall == "auto")
  {
    j["wall_choice"] = {{"requested", "auto"}, {"wall", s.choice.wall}, {"reason", s.choice.reason}};
    if (s.choice.bending_effect >= 0)
      j["wall_choice"]["bending_effect_estimate"] = s.choice.bending_effect;
  }
  if (sc.goal_given || sc.until_steady)
    j["goal"] = {{"quantity", sc.goal_quantity}, {"tolerance", sc.goal_tolerance},
                 {"at", sc.until_steady ? std::string("steady") : fmt::format("{:g}", sc.t_end)}};
  j["model"] = wall.name();
  j["law"] = wall.law();
  j["Ca_s"] = wp.Ca_s;
  if (wp.Ca_v)
    j["Ca_v"] = *wp.Ca_v;
  for (const auto& [k, v] : wall.diagnostics())
    j[k] = v;
  j["wall_seconds"] = wall_seconds;
  j["seconds_per_step"] = step ? work / step : 0.0;
  j["seconds_per_evaluation"] = velocity.evaluations ? work / velocity.evaluations : 0.0;
  j["wall_model_seconds"] = velocity.t_wall;
  j["fluid_seconds"] = velocity.t_fluid;
  if (s.contrast)
  {
    // The viscosity contrast's GMRES (driver/contrast_solve.h): per velocity evaluation.
    const auto& c = *s.contrast;
    j["viscosity_ratio"] = c.lambda();
    j["contrast_gmres_rtol"] = c.rtol();
    j["contrast_krylov_iterations_mean"] = c.solves ? double(c.iterations) / double(c.solves) : 0.0;
    j["contrast_krylov_iterations_max"] = c.iterations_max;
    j["contrast_residual_last"] = c.residual_last;
    j["contrast_seconds"] = c.seconds;
  }
  j["loop_seconds"] = t_loop; // the time loop: fluid + wall + the rest (shape, output)
  if (resumed_from_step >= 0)
  {
    // Every *_seconds above adds up all parts of the run; these are this part's.
    j["this_part_seconds"] = wall_seconds_part;
    j["this_part_loop_seconds"] = t_loop_part;
  }
  {
    struct rusage ru{};
    if (::getrusage(RUSAGE_SELF, &ru) == 0)
      j["memory_peak_MB"] = double(ru.ru_maxrss) / 1024.0; // this process (rank 0)
  }
  j["mpi_ranks"] = s.nranks;
  j["omp_threads"] = omp_get_max_threads();
  j["volume_rel_change"] = shape.volume / shape0.volume - 1;
  j["area_rel_change"] = shape.area / shape0.area - 1;
  return j;
}

int report_end(const RunSetup& s, const RunState& st, const LoopOutcome& o,
               const geometry::ShapeMeasures& shape, const geometry::ShapeMeasures& shape0,
               const std::string& output_error, bool output_failed,
               const std::vector<std::string>& warnings, const std::string& saddle_message,
               const RunSeconds& seconds, const std::string& out_dir, std::ostream& out,
               std::ostream& err)
{
  const io::Scene& sc = s.sc;
  const double t = st.t;
  const double ell = s.ell;
  const double dx = s.dx;
  const std::size_t step = st.step;
  const bool adaptive = s.adaptive();
  const double dt = s.step.dt;
  const double dt19 = s.step.dt19;
  const double dt_rho = s.step.dt_rho;
  const std::string& failure = o.verdict.failure;
  const bool drift = o.verdict.drift;
  const int stop_signal = o.stop_signal;
  const auto& integrator = s.integrator;
  const CapsuleVelocity& velocity = s.velocity;
  const wall::WallModel& wall = *s.wall;
  const wall::WallParameters& wp = s.wp;
  const bool rkc = time::integrator_kind(sc.scheme).stabilized;
  const double work = velocity.t_wall + velocity.t_fluid;
  if (output_failed)
  {
    // Every rank returns the same code; rank 0 has the message.
    err << fmt::format("capsule: output error: {}.\n  The run stopped at t = {:.4g} (step {}); "
                       "the files written before are intact.\n",
                       output_error, t, step);
    return ExitCode::output_error;
  }

  if (!failure.empty() && drift)
  {
    err << fmt::format(
        "capsule: the run stopped at t = {:.4g} (step {}): {}.\n"
        "  The volume drifted slowly ({:.2g} % per unit time on average, {:.2g} % in the last "
        "step): this is the volume error of the discretization over a long run, not an "
        "instability, and a smaller dt will not remove it.\n"
        "  Use a finer mesh (the drift shrinks as the mesh is refined), or raise "
        "stop.max_volume_change.\n"
        "  The output in {} stops at the last good step.\n",
        t, step + 1, failure, 100 * (shape.volume / shape0.volume - 1) / std::max(t, 1e-300),
        100 * o.verdict.last_dv_step, out_dir);
    return ExitCode::unstable;
  }
  if (!failure.empty())
  {
    err << fmt::format("capsule: the run went unstable at t = {:.4g} (step {}): {}.\n", t,
                       step + 1, failure);
    if (!saddle_message.empty())
      err << "  Why: " << saddle_message << ".\n";
    else if (adaptive && rkc)
      err << fmt::format("  {} chose its steps for time.tolerance = {:.3g} and its stages for "
                         "the spectral radius {:.4g}.\n  Try a smaller time.tolerance (e.g. "
                         "{:.3g}).\n",
                         time::integrator_kind(sc.scheme).title, s.tolerance.tolerance,
                         integrator->spectral_radius(), s.tolerance.tolerance / 10);
    else if (adaptive)
      err << fmt::format("  {} chose its steps for time.tolerance = {:.3g}.\n  Try a smaller "
                         "time.tolerance (e.g. {:.3g}).\n",
                         time::integrator_kind(sc.scheme).title, s.tolerance.tolerance,
                         s.tolerance.tolerance / 10);
    else if (time::integrator_kind(sc.scheme).linearly_implicit)
      err << fmt::format("  {} took the fixed time.dt = {:.4g}.\n  Try time.dt = {:.3g} (or "
                         "leave time.dt unset for error control).\n",
                         time::integrator_kind(sc.scheme).title, dt, dt / 4);
    else if (rkc)
      err << fmt::format("  {} took the fixed time.dt = {:.4g} with stages for the spectral "
                         "radius {:.4g}.\n  Try time.dt = {:.3g} (or leave time.dt unset "
                         "for error control).\n",
                         time::integrator_kind(sc.scheme).title, dt, integrator->spectral_radius(), dt / 4);
    else
    {
      err << fmt::format(
          "  {} is stable only for dt < ~{} dx Ca_s / (ell (1 + Ca_s)) = {:.3g} "
          "(Eq. 19, measured for the Hooke membrane); here dt = {:.4g}.\n",
          time::integrator_kind(sc.scheme).title, time::eq19_constant,
          time::stability_time_step(dx, ell, wp.Ca_s, s.g), dt);
      if (sc.dt && dt > std::min(dt19, dt_rho))
        err << fmt::format("  Try time.dt = {:.3g} (or leave time.dt unset for the "
                           "default {:.3g}).\n",
                           std::min(dt / 4, dt19), dt19);
      else
        err << fmt::format("  Try time.dt = {:.3g}, or time.scheme = \"rkc\" (stages "
                           "follow the wall's spectral radius).\n",
                           dt / 4);
    }
    err << fmt::format("  The output in {} stops at the last good step.\n", out_dir);
    return ExitCode::unstable;
  }
  if (stop_signal)
  {
    out << fmt::format("capsule: interrupted by {} at t = {:.4g} (step {}, of t_end = {}): "
                       "D12 = {:.5f}; the output in {} is complete up to that step{}.\n",
                       stop_signal == SIGINT ? "SIGINT" : "SIGTERM", t, step, sc.t_end,
                       shape.D12, out_dir,
                       o.checkpoints_written ? fmt::format(", and its checkpoint continues "
                                                         "it: capsule resume {}", out_dir)
                                           : std::string());
    return stop_signal == SIGINT ? ExitCode::interrupted_by_sigint
                                 : ExitCode::interrupted_by_sigterm;
  }
  for (const auto& w : warnings)
    out << "capsule: warning: " << w << "\n";
  out << fmt::format("capsule: t = {:.4g}: D12 = {:.5f}, theta/pi = {:.4f}, L1/ell = {:.4f}, "
                     "L2/ell = {:.4f}, L3/ell = {:.4f}; volume change {:.2e}, area change "
                     "{:.2e}; {:.1f} s ({:.3g} s/step)\n",
                     t, shape.D12, shape.theta / M_PI, shape.L1 / ell, shape.L2 / ell,
                     shape.L3 / ell, shape.volume / shape0.volume - 1,
                     shape.area / shape0.area - 1, seconds.run_before + seconds.run_part, step ? work / step : 0.0);
  return ExitCode::ok;
}

} // namespace capsule::driver
