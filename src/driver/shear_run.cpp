#include "driver/shear_run.h"

#include "fluid/stokeslet.h"
#include "geometry/inertia_ellipsoid.h"
#include "geometry/plane_section.h"
#include "io/output.h"
#include "io/progress.h"
#include "io/xdmf_writer.h"
#include "mesh/mesh_source.h"
#include "wall/membrane_wall.h"
#include "wall/shell_wall.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <mpi.h>
#include <omp.h>
#include <ostream>
#include <sstream>

namespace capsule::driver
{
namespace
{
using clock = std::chrono::steady_clock;
double seconds_since(clock::time_point t0)
{
  return std::chrono::duration<double>(clock::now() - t0).count();
}

/// Area-weighted node normals of the deformed surface.
std::vector<double> node_normals(std::span<const double> x, std::span<const std::int32_t> tri)
{
  std::vector<double> n(x.size(), 0.0);
  for (std::size_t e = 0; e < tri.size() / 3; ++e)
  {
    const auto* v = &tri[3 * e];
    double a[3], b[3];
    for (int d = 0; d < 3; ++d)
    {
      a[d] = x[3 * v[1] + d] - x[3 * v[0] + d];
      b[d] = x[3 * v[2] + d] - x[3 * v[0] + d];
    }
    double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d)
        n[3 * v[k] + d] += c[d];
  }
  for (std::size_t i = 0; i < x.size() / 3; ++i)
  {
    double l = std::sqrt(n[3 * i] * n[3 * i] + n[3 * i + 1] * n[3 * i + 1]
                         + n[3 * i + 2] * n[3 * i + 2]);
    for (int d = 0; d < 3; ++d)
      n[3 * i + d] /= l;
  }
  return n;
}
} // namespace

double stability_time_step(double dx, double ell, double Ca_s)
{
  return eq19_constant * dx * Ca_s / (ell * (1 + Ca_s));
}

double default_time_step(double dx, double ell, double Ca_s)
{
  return eq19_safety * stability_time_step(dx, ell, Ca_s);
}

int run_shear(const io::Scene& sc, const std::string& out_dir, std::ostream& log,
              bool progress)
{
  const auto t_start = clock::now();
  // --- Everything that can fail on input, before any output is written.
  mesh::SurfaceMesh m = mesh::load_surface_mesh(sc.mesh, sc.radius, sc.base_dir);
  const double ell = sc.radius, mu = 1.0, gamma_dot = 1.0;
  const double G_s = mu * gamma_dot * ell / sc.Ca_s; // Eq. 17
  std::unique_ptr<wall::WallModel> wall_model;
  if (sc.wall == "shell")
    wall_model = std::make_unique<wall::ShellWall>(m, G_s / (*sc.thickness * ell),
                                                   *sc.thickness * ell, 0.5);
  else
    wall_model = std::make_unique<wall::MembraneWall>(m, sc.law, G_s, sc.law_parameters);
  wall::WallModel& wall = *wall_model;
  const double dx = mesh::table1_mesh_size(m);
  const double dt = sc.dt ? *sc.dt : default_time_step(dx, ell, sc.Ca_s);
  const auto nsteps = static_cast<std::size_t>(std::ceil(sc.t_end / dt - 1e-9));
  const double fields_dt = sc.fields_interval ? *sc.fields_interval : sc.t_end / 40;
  fluid::StokesletOptions fopt;
  fopt.near_factor = sc.near_factor;
  fopt.singular_points = sc.singular_points;
  fopt.far_rule = fluid::far_rule_from_string(sc.far_rule);
  fopt.correction_factor = sc.correction_factor;

  // MPI: every rank holds the whole surface and time loop; the wall is assembled on
  // the distributed DOLFINx mesh, the Stokeslet targets are split into contiguous
  // blocks and summed. Rank 0 alone writes.
  int rank = 0, nranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &nranks);
  const bool root = rank == 0;
  {
    const std::size_t n = m.num_nodes();
    fopt.target_begin = n * rank / nranks;
    fopt.target_end = n * (rank + 1) / nranks;
  }
  std::ostringstream discard;
  std::ostream& out = root ? log : discard;
  std::unique_ptr<io::HistoryWriter> history;
  std::unique_ptr<io::XdmfWriter> fields;
  if (root)
  {
    std::filesystem::create_directories(out_dir);
    history = std::make_unique<io::HistoryWriter>(
        (std::filesystem::path(out_dir) / "history.csv").string());
    if (sc.fields)
      fields = std::make_unique<io::XdmfWriter>(out_dir, "fields", m.triangles, m.num_nodes());
  }

  out << fmt::format("capsule: {} ({} triangles, {} nodes, dx/ell = {:.4f}), {}, Ca_s = {}, "
                     "dt = {:.4g}, {} steps to t = {}\n",
                     m.source, m.num_triangles(), m.num_nodes(), dx / ell, wall.name(),
                     sc.Ca_s, dt, nsteps, sc.t_end);

  const std::size_t nn = m.num_nodes();
  std::vector<double> x = m.x, q(3 * nn), v(3 * nn), xn(3 * nn), q2, v2;
  const bool heun = sc.scheme == "heun";
  if (heun)
    q2.resize(3 * nn), v2.resize(3 * nn);
  const auto shape0 = geometry::inertia_ellipsoid(x, m.triangles);
  auto shape = shape0;
  if (history)
    history->write(0.0, shape);

  // Sections of the shape by the shear plane (z = z_c) and the yz plane (x = x_c).
  auto write_profiles = [&](const std::filesystem::path& dir, const std::string& suffix)
  {
    for (auto [axis, name, cols] : {std::tuple{2, "profile_xy", "x0,y0,x1,y1"},
                                    std::tuple{0, "profile_yz", "y0,z0,y1,z1"}})
    {
      std::ofstream f(dir / (std::string(name) + suffix + ".csv"));
      f << cols << "\n";
      f.precision(10);
      for (const auto& sg : geometry::plane_section(x, m.triangles, axis, shape.centroid[axis]))
        f << sg[0] << ',' << sg[1] << ',' << sg[2] << ',' << sg[3] << '\n';
    }
  };

  double last_frame_t = -1;
  auto write_frame = [&](double t)
  {
    if (!sc.fields)
      return;
    last_frame_t = t;
    auto tens = wall.principal_tensions(); // collective
    if (!fields)
      return;
    std::vector<double> disp(3 * nn), qn(nn);
    auto n = node_normals(x, m.triangles);
    for (std::size_t i = 0; i < nn; ++i)
    {
      for (int d = 0; d < 3; ++d)
        disp[3 * i + d] = x[3 * i + d] - m.x[3 * i + d];
      qn[i] = (q[3 * i] * n[3 * i] + q[3 * i + 1] * n[3 * i + 1] + q[3 * i + 2] * n[3 * i + 2])
              / G_s;
    }
    fields->begin_frame(t, x);
    fields->node_field("displacement", disp, 3);
    fields->node_field("load", q, 3);
    fields->node_field("normal_load_over_Gs", qn, 1);
    std::vector<double> t1(tens.size() / 2), t2(tens.size() / 2);
    for (std::size_t e = 0; e < t1.size(); ++e)
      t1[e] = tens[2 * e] / G_s, t2[e] = tens[2 * e + 1] / G_s;
    fields->cell_field("tension1_over_Gs", t1, 1);
    fields->cell_field("tension2_over_Gs", t2, 1);
    fields->end_frame();
    // The profiles of every frame (wrinkle analysis over time, Sec. IV D).
    const auto pdir = std::filesystem::path(out_dir) / "profiles";
    std::filesystem::create_directories(pdir);
    write_profiles(pdir, fmt::format("_t{:.4f}", t));
  };

  double t = 0, t_wall = 0, t_fluid = 0, next_frame = 0;
  std::string failure;
  std::size_t step = 0;
  io::ProgressBar bar(nsteps, progress && root);
  const auto t_loop0 = clock::now();
  for (; step < nsteps; ++step)
  {
    const double h = std::min(dt, sc.t_end - t);
    // Velocity of the nodes at positions pos: wall load (Eq. 22-24a), Stokeslet
    // integral (Eq. 14) and the undisturbed flow (Eq. 1).
    double vmax = 0, ymax = 0;
    bool finite = true;
    std::string wall_failure;
    auto velocity = [&](const std::vector<double>& pos, std::vector<double>& qv,
                        std::vector<double>& vel, bool frame)
    {
      auto t0 = clock::now();
      try
      {
        wall.load(pos, qv);
      }
      catch (const std::runtime_error& e)
      {
        // A wall solve that fails on a shape the flow has torn apart is the symptom
        // of an unstable step; reported as such (exit 3), with the last good output.
        wall_failure = e.what();
        finite = false;
        return;
      }
      t_wall += seconds_since(t0);
      if (frame && t >= next_frame - 1e-12)
      {
        write_frame(t);
        next_frame += fields_dt;
      }
      t0 = clock::now();
      fluid::stokeslet_velocity(pos, m.triangles, qv, mu, vel, fopt);
      if (nranks > 1)
        MPI_Allreduce(MPI_IN_PLACE, vel.data(), static_cast<int>(vel.size()), MPI_DOUBLE,
                      MPI_SUM, MPI_COMM_WORLD);
      t_fluid += seconds_since(t0);
      for (std::size_t i = 0; i < nn; ++i)
      {
        vel[3 * i] += gamma_dot * pos[3 * i + 1];
        double s2 = vel[3 * i] * vel[3 * i] + vel[3 * i + 1] * vel[3 * i + 1]
                    + vel[3 * i + 2] * vel[3 * i + 2];
        finite = finite && std::isfinite(s2);
        vmax = std::max(vmax, std::sqrt(s2));
        ymax = std::max(ymax, std::abs(pos[3 * i + 1]));
      }
    };
    velocity(x, q, v, true);
    for (std::size_t k = 0; k < 3 * nn; ++k)
      xn[k] = x[k] + h * v[k]; // explicit Euler (Eq. 15)
    if (heun && finite)
    {
      // Heun (explicit trapezoidal rule): average the velocities at x and at the
      // Euler predictor; second order in dt, same real stability interval as Euler.
      velocity(xn, q2, v2, false);
      for (std::size_t k = 0; k < 3 * nn; ++k)
        xn[k] = x[k] + 0.5 * h * (v[k] + v2[k]);
    }
    auto sn = geometry::inertia_ellipsoid(xn, m.triangles);
    const double dv = sn.volume / shape0.volume - 1, ar = sn.area / shape0.area;
    if (!wall_failure.empty())
      failure = "the wall solve failed (" + wall_failure + ")";
    else if (!finite || !std::isfinite(sn.volume) || !std::isfinite(sn.area))
      failure = "the velocity or positions are no longer finite";
    else if (vmax > 20 * std::max(gamma_dot * ymax, gamma_dot * ell))
      failure = fmt::format("a node moves at {:.3g} ell*gamma_dot, far above the flow speed",
                            vmax);
    else if (std::abs(dv) > sc.max_volume_change)
      failure = fmt::format("the volume changed by {:.2f}% (stop.max_volume_change = {})",
                            100 * dv, sc.max_volume_change);
    else if (ar > sc.max_area_ratio || ar < 1.0 / sc.max_area_ratio)
      failure = fmt::format("the area ratio reached {:.3f} (stop.max_area_ratio = {})", ar,
                            sc.max_area_ratio);
    if (!failure.empty())
      break;
    wall.accept();
    x.swap(xn);
    t += h;
    shape = sn;
    if (history)
      history->write(t, shape);
    bar.update(step + 1, fmt::format("t={:.3f} D12={:.4f}", t, shape.D12));
  }
  bar.finish();
  const double t_loop = seconds_since(t_loop0);
  // Final frame: the state at t_end, or the last good state of a run that blew up.
  if (sc.fields && last_frame_t != t)
  {
    try
    {
      wall.load(x, q);
      write_frame(t);
    }
    catch (const std::runtime_error& e)
    {
      // The wall state did not survive the failed step: keep the frames written so far.
      out << "capsule: no final field frame (" << e.what() << ")\n";
    }
  }

  // Profiles of the final shape.
  if (root)
    write_profiles(out_dir, "");

  const double wall_seconds = seconds_since(t_start);
  nlohmann::json j;
  j["status"] = failure.empty() ? "ok" : "unstable";
  if (!failure.empty())
    j["message"] = failure;
  j["t"] = t;
  j["t_end"] = sc.t_end;
  j["D12"] = shape.D12;
  j["theta_over_pi"] = shape.theta / M_PI;
  j["L1"] = shape.L1 / ell;
  j["L2"] = shape.L2 / ell;
  j["L3"] = shape.L3 / ell;
  j["steps"] = step;
  j["dt"] = dt;
  j["dt_source"] = sc.dt ? "scene" : "Eq. 19 default";
  j["scheme"] = sc.scheme;
  j["n_elements"] = m.num_triangles();
  j["n_nodes"] = nn;
  j["mesh"] = m.source;
  j["dx_over_ell"] = dx / ell;
  j["wall"] = sc.wall;
  j["model"] = wall.name();
  j["law"] = sc.wall == "shell" ? "hooke (3D, nu = 1/2)" : sc.law;
  j["Ca_s"] = sc.Ca_s;
  if (sc.thickness)
  {
    j["thickness"] = *sc.thickness;
    j["Ca_v"] = sc.Ca_s * *sc.thickness;
    j["K_b"] = *sc.thickness * *sc.thickness / 3; // Eq. 18 for nu = 1/2
  }
  for (const auto& [k, v] : wall.diagnostics())
    j[k] = v;
  j["wall_seconds"] = wall_seconds;
  j["seconds_per_step"] = step ? (t_wall + t_fluid) / step : 0.0;
  j["wall_model_seconds"] = t_wall;
  j["fluid_seconds"] = t_fluid;
  j["loop_seconds"] = t_loop; // the time loop: fluid + wall + the rest (shape, output)
  j["mpi_ranks"] = nranks;
  j["omp_threads"] = omp_get_max_threads();
  j["volume_rel_change"] = shape.volume / shape0.volume - 1;
  j["area_rel_change"] = shape.area / shape0.area - 1;
  if (root)
    io::write_json_atomically((std::filesystem::path(out_dir) / "summary.json").string(), j);

  if (!failure.empty())
  {
    double dt19 = default_time_step(dx, ell, sc.Ca_s);
    out << fmt::format(
        "capsule: the run went unstable at t = {:.4g} (step {}): {}.\n"
        "  {} is stable only for dt < ~{} dx Ca_s / (ell (1 + Ca_s)) = {:.3g} "
        "(Eq. 19, measured); here dt = {:.4g}.\n"
        "  Try time.dt = {:.3g} (or leave time.dt unset for the default {:.3g}).\n"
        "  The output in {} stops at the last good step.\n",
        t, step + 1, failure, sc.scheme == "heun" ? "Heun" : "Explicit Euler", eq19_constant, stability_time_step(dx, ell, sc.Ca_s), dt,
        std::min(dt / 4, dt19), dt19, out_dir);
    return ExitCode::unstable;
  }
  out << fmt::format("capsule: t = {:.4g}: D12 = {:.5f}, theta/pi = {:.4f}, L1/ell = {:.4f}, "
                     "L2/ell = {:.4f}, L3/ell = {:.4f}; volume change {:.2e}, area change "
                     "{:.2e}; {:.1f} s ({:.3g} s/step)\n",
                     t, shape.D12, shape.theta / M_PI, shape.L1 / ell, shape.L2 / ell,
                     shape.L3 / ell, shape.volume / shape0.volume - 1,
                     shape.area / shape0.area - 1, wall_seconds,
                     step ? (t_wall + t_fluid) / step : 0.0);
  return ExitCode::ok;
}

} // namespace capsule::driver
