#include "driver/capsule_run.h"

#include "driver/model_choice.h"
#include "driver/plan.h"

#include "flow/flow_factory.h"
#include "fluid/stokeslet.h"
#include "fluid/stokeslet_p2.h"
#include "geometry/inertia_ellipsoid.h"
#include "geometry/mesh_roughness.h"
#include "io/checkpoint.h"
#include "io/output.h"
#include "io/output_monitor.h"
#include "io/progress.h"
#include "mesh/mesh_source.h"
#include "time/explicit_euler.h"
#include "time/heun.h"
#include "time/rkc.h"
#include "time/time_step.h"
#include "wall/wall_factory.h"

#include <array>
#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <csignal>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>
#include <cmath>
#include <fmt/format.h>
#include <mpi.h>
#include <nlohmann/json.hpp>
#include <omp.h>
#include <iostream>
#include <ostream>
#include <set>
#include <sstream>

namespace capsule::driver
{
namespace
{
/// Mesh-scale buckling warning: the roughness in excess of the wall's ellipsoid of inertia
/// (geometry::mesh_roughness_excess) above this many times the undeformed mesh's own
/// roughness. Measured (docs/plan.md): the Hooke membrane at Ca_s = 0.01 that buckles on
/// icosphere:1280 (D12 +13 % by t = 4) 20x; smooth shapes 0.25-2.1x (Ca_s 0.01-1.0,
/// icosphere:320 and 1280, the largest at Ca_s 1.0 on icosphere:320).
constexpr double kBucklingRoughness = 4.0;
/// The reference roughness is at least this (in edge lengths): a mesh with no roughness
/// of its own (an octahedron, every node alike) would otherwise make any excess an
/// infinite multiple (issue 20). Below the finest ladder mesh's own (icosphere:20480,
/// 2.7e-4), so it changes nothing there.
constexpr double kBucklingRoughnessFloor = 1e-4;
/// The signal (SIGINT, SIGTERM) received during a run, 0 if none.
volatile std::sig_atomic_t received_signal = 0;
/// The first signal stops the run after the current step; a second one stops it at once
/// (issue 20: one step on a huge mesh can take many minutes). Everything on disk is
/// whole at any instant (atomic renames, whole history rows), so the last checkpoint
/// resumes the run.
extern "C" void on_stop_signal(int sig)
{
  if (received_signal != 0)
  {
    static const char msg[] = "\ncapsule: second stop signal: stopping now, within the step; "
                              "the last checkpoint (if any) is kept: capsule resume DIR\n";
    [[maybe_unused]] auto n = ::write(2, msg, sizeof msg - 1);
    ::_exit(128 + sig);
  }
  received_signal = sig;
  static const char msg[] = "\ncapsule: stop signal received: stopping after the current "
                            "step (send it again to stop at once)\n";
  [[maybe_unused]] auto n = ::write(2, msg, sizeof msg - 1);
}

/// SIGINT and SIGTERM handlers for the lifetime of a run (restored afterwards).
struct StopSignals
{
  struct sigaction old_int{}, old_term{};
  StopSignals()
  {
    received_signal = 0;
    struct sigaction sa{};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~StopSignals()
  {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
};

using clock = std::chrono::steady_clock;
double seconds_since(clock::time_point t0)
{
  return std::chrono::duration<double>(clock::now() - t0).count();
}

/// Node velocities of Eq. 15: wall load (Eq. 22-24a), Stokeslet integral (Eq. 14) and the
/// undisturbed flow. Keeps the load of the last evaluation and what run-away detection
/// needs; throws time::EvaluationFailure when the wall solve fails or a value is not
/// finite.
struct CapsuleVelocity
{
  const mesh::SurfaceMesh& m;
  wall::WallModel& wall;
  const flow::BackgroundFlow& flow;
  const fluid::StokesletOptions& fopt;
  int nranks = 1;
  double mu = 1;
  std::vector<double> q;          // load of the last evaluation
  double vmax = 0, umax = 0;      // largest node / undisturbed speed since reset()
  double t_wall = 0, t_fluid = 0; // seconds
  long evaluations = 0;

  void reset() { vmax = umax = 0; }

  void operator()(std::span<const double> pos, std::span<double> vel)
  {
    q.resize(pos.size());
    auto t0 = clock::now();
    try
    {
      wall.load(pos, q);
    }
    catch (const std::runtime_error& e)
    {
      // A wall solve that fails on a shape the flow has torn apart is the symptom of
      // an unstable step; reported as such (exit 3), with the last good output.
      throw time::EvaluationFailure(std::string("the wall solve failed (") + e.what() + ")");
    }
    t_wall += seconds_since(t0);
    t0 = clock::now();
    if (m.order == 2)
      fluid::stokeslet_velocity_p2(pos, m.triangles, q, mu, vel, fopt);
    else
      fluid::stokeslet_velocity(pos, m.triangles, q, mu, vel, fopt);
    if (nranks > 1)
      MPI_Allreduce(MPI_IN_PLACE, vel.data(), static_cast<int>(vel.size()), MPI_DOUBLE,
                    MPI_SUM, MPI_COMM_WORLD);
    t_fluid += seconds_since(t0);
    flow.add_velocity(pos, vel);
    ++evaluations;
    bool finite = true;
    for (std::size_t i = 0; i < pos.size() / 3; ++i)
    {
      double s2 = vel[3 * i] * vel[3 * i] + vel[3 * i + 1] * vel[3 * i + 1]
                  + vel[3 * i + 2] * vel[3 * i + 2];
      finite = finite && std::isfinite(s2);
      vmax = std::max(vmax, std::sqrt(s2));
    }
    umax = std::max(umax, flow.max_speed(pos));
    if (!finite)
      throw time::EvaluationFailure("the velocity or positions are no longer finite");
  }
};

/// The integrator of time.scheme.
std::unique_ptr<time::Integrator> make_integrator(const io::Scene& sc)
{
  if (sc.scheme == "heun")
    return std::make_unique<time::Heun>();
  if (sc.scheme == "rkc")
  {
    time::RkcOptions o;
    o.tolerance = sc.tolerance;
    o.fixed_step = sc.dt;
    o.spectral_refresh = sc.spectral_refresh;
    o.max_stages = sc.max_stages;
    o.fixed_stages = sc.stages;
    o.length_scale = sc.radius;
    return std::make_unique<time::Rkc>(o);
  }
  return std::make_unique<time::ExplicitEuler>();
}

/// FNV-1a hash of the running executable: two builds of different code never share it.
std::string executable_hash()
{
  std::ifstream f("/proc/self/exe", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return fmt::format("{:016x}", io::fnv1a(bytes.data(), bytes.size()));
}

/// What a checkpoint must share with the run that resumes it: every setting of the
/// scene, the mesh (node and triangle hash), the time step, the MPI ranks and the build.
nlohmann::json run_identity(const io::Scene& sc, const mesh::SurfaceMesh& m, double dt,
                            int nranks)
{
  nlohmann::json id;
  for (const auto& [k, v] : io::scene_settings(sc))
    id["scene"][k] = v;
  std::uint64_t h = io::fnv1a(m.x.data(), m.x.size() * sizeof(double));
  h = io::fnv1a(m.triangles.data(), m.triangles.size() * sizeof(m.triangles[0]), h);
  id["mesh"] = fmt::format("{} ({} nodes, {} triangles, hash {:016x})", m.source,
                           m.num_nodes(), m.num_triangles(), h);
  id["dt"] = io::hex_bits(dt);
  id["mpi_ranks"] = nranks;
  id["build"] = fmt::format("{} (executable hash {})", CAPSULE_VERSION, executable_hash());
  return id;
}

/// Throws CheckpointError listing every difference between a checkpoint's identity and
/// this run's.
void check_identity(const nlohmann::json& ck, const nlohmann::json& now, const std::string& dir)
{
  std::vector<std::string> diff;
  auto text = [](const nlohmann::json& j) { return j.is_string() ? j.get<std::string>() : j.dump(); };
  // The time step is compared bit for bit and shown as a number.
  auto shown = [&](const std::string& key, const nlohmann::json& j)
  {
    if (key == "dt" && j.is_string())
      return fmt::format("{:.17g}", io::double_from_hex_bits(j.get<std::string>()));
    return text(j);
  };
  for (const std::string key : {"mesh", "dt", "mpi_ranks", "build"})
    if (ck.value(key, nlohmann::json()) != now[key])
      diff.push_back(fmt::format("{}: checkpoint {}, this run {}", key,
                                 shown(key, ck.value(key, nlohmann::json("none"))),
                                 shown(key, now[key])));
  const auto& a = ck.value("scene", nlohmann::json::object());
  const auto& b = now["scene"];
  std::set<std::string> keys;
  for (auto it = a.begin(); it != a.end(); ++it)
    keys.insert(it.key());
  for (auto it = b.begin(); it != b.end(); ++it)
    keys.insert(it.key());
  for (const auto& k : keys)
  {
    const auto va = a.contains(k) ? text(a[k]) : std::string("(absent)");
    const auto vb = b.contains(k) ? text(b[k]) : std::string("(absent)");
    if (va != vb)
      diff.push_back(fmt::format("{}: checkpoint {}, this scene {}", k, va, vb));
  }
  if (!diff.empty())
  {
    std::string msg = "the checkpoint in '" + dir + "' belongs to another run, so it cannot "
                      "be resumed here:";
    for (const auto& d : diff)
      msg += "\n  " + d;
    msg += "\n  Resume with the scene and build that wrote it, or start afresh without "
           "--resume.";
    throw io::CheckpointError(msg);
  }
}

std::string scheme_title(const std::string& s)
{
  return s == "heun" ? "Heun" : s == "rkc" ? "RKC" : "Explicit Euler";
}
} // namespace

int run_capsule(const io::Scene& scene_in, const std::string& out_dir, std::ostream& log,
                bool progress, bool resume, std::ostream* err_stream)
{
  const auto t_start = clock::now();
  // capsule.wall = "auto": the model the scene needs (issue 11), with its reason.
  ModelChoice choice;
  const io::Scene sc = resolve_wall(scene_in, &choice);
  // --- Everything that can fail on input, before any output is written.
  mesh::SurfaceMesh m
      = mesh::load_surface_mesh(sc.mesh, sc.radius, sc.base_dir, sc.element == "p2" ? 2 : 1);
  const double ell = sc.radius, mu = 1.0;
  const wall::WallParameters wp = wall::wall_parameters(sc);
  const std::unique_ptr<flow::BackgroundFlow> flow = flow::make_flow(sc);
  const double g = flow::shear_equivalent_factor(*flow);
  std::unique_ptr<wall::WallModel> wall_model = wall::make_wall(sc, m);
  wall::WallModel& wall = *wall_model;
  const double dx = mesh::table1_mesh_size(m);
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
  std::ostream& err = !root ? discard : err_stream ? *err_stream : std::cerr;

  const std::size_t nn = m.num_nodes();
  CapsuleVelocity velocity{m, wall, *flow, fopt, nranks, mu, {}};
  auto integrator = make_integrator(sc);
  time::Rkc* rkc = dynamic_cast<time::Rkc*>(integrator.get());

  // --- Time step. Euler and Heun: half the measured Eq. 19 bound (measured for the
  // Hooke membrane), scaled down by the ratio of spectral radii rho_Hooke / rho_wall of
  // the velocity Jacobian at t = 0 where this wall is stiffer (stiff laws such as Skalak
  // with a large C, thick shells). Both radii are estimated on separate probe walls so
  // that the run itself is unchanged. RKC: the error control chooses dt, the spectral
  // radius the stages.
  double dt = 0, rho0 = 0, rho_hooke = 0;
  std::string dt_source = "scene";
  // Six-node triangles: the nodes are dx/2 apart, the bound is taken at that spacing.
  const double dt19 = time::default_time_step(m.order == 2 ? dx / 2 : dx, ell, wp.Ca_s, g);
  double dt_rho = INFINITY;
  auto spectral_radius_at_rest = [&](const io::Scene& probe_scene)
  {
    auto probe_wall = wall::make_wall(probe_scene, m);
    CapsuleVelocity probe{m, *probe_wall, *flow, fopt, nranks, mu, {}};
    time::RkcOptions po;
    po.length_scale = ell;
    time::Rkc estimator(po);
    std::vector<double> v(3 * nn);
    probe(m.x, v);
    return estimator.estimate_spectral_radius(m.x, v, std::ref(probe));
  };
  if (!sc.dt && !rkc)
  {
    dt = dt19;
    dt_source = "Eq. 19 default";
    if (!(sc.wall == "membrane" && sc.law == "hooke"))
    {
      io::Scene hooke = sc;
      hooke.wall = "membrane", hooke.law = "hooke", hooke.law_parameters.clear();
      hooke.Ca_s = wp.Ca_s, hooke.Ca_v.reset();
      rho_hooke = spectral_radius_at_rest(hooke);
      rho0 = spectral_radius_at_rest(sc);
      // The power-iteration estimates scatter by ~1 %; within 10 % the wall counts as
      // no stiffer than the Hooke membrane that Eq. 19 was measured on.
      dt_rho = dt19 * 1.1 * rho_hooke / rho0;
      if (dt_rho < dt)
        dt = dt_rho, dt_source = "Eq. 19 default scaled by the spectral radius";
    }
  }
  else if (sc.dt)
    dt = *sc.dt;
  const bool adaptive = integrator->adaptive();
  if (!adaptive && !(sc.t_end / dt <= sc.max_steps))
    throw io::SceneError(fmt::format(
        "{}: the default dt = {:.3g} (from {}) makes {:.3g} steps to time.t_end = {}, more "
        "than time.max_steps = {:.3g}: check flow.Ca_s and the mesh, or raise time.max_steps",
        sc.file.empty() ? "scene" : sc.file, dt, dt_source, sc.t_end / dt, sc.t_end,
        sc.max_steps));
  const auto nsteps
      = adaptive ? std::size_t(0) : static_cast<std::size_t>(std::ceil(sc.t_end / dt - 1e-9));

  // --- Resume: the checkpoint must come from this scene, mesh and build (read on every
  // rank, each its own part; any rank's failure stops all).
  const nlohmann::json identity = run_identity(sc, m, dt, nranks);
  io::CheckpointData ck;
  if (resume)
  {
    std::string err;
    try
    {
      ck = io::read_checkpoint(out_dir);
      check_identity(ck.meta.value("identity", nlohmann::json::object()), identity, out_dir);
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
  }
  const nlohmann::json ck_output = resume ? ck.meta.at("output") : nlohmann::json();
  io::OutputMonitor monitor(out_dir, m, wp.G_s, sc.fields, fields_dt, root,
                            resume ? &ck_output : nullptr);
  if (adaptive)
    out << fmt::format("capsule: {} ({} triangles, {} nodes, dx/ell = {:.4f}), {}, {}, Ca_s = {}, "
                       "rkc with time.tolerance = {:.3g} (adaptive dt) to t = {}\n",
                       m.source + (m.order == 2 ? " P2" : ""), m.num_triangles(), m.num_nodes(),
                       dx / ell, wall.name(), flow->name(), wp.Ca_s, sc.tolerance, sc.t_end);
  else
    out << fmt::format("capsule: {} ({} triangles, {} nodes, dx/ell = {:.4f}), {}, Ca_s = {}, "
                       "dt = {:.4g}, {} steps to t = {}\n",
                       m.source + (m.order == 2 ? " P2" : ""), m.num_triangles(), m.num_nodes(),
                       dx / ell, wall.name(), wp.Ca_s, dt, nsteps, sc.t_end);
  if (scene_in.wall == "auto")
    out << fmt::format("capsule: capsule.wall = auto -> {}: {}\n", choice.wall, choice.reason);
  if (sc.until_steady)
    out << fmt::format("capsule: until steady (stop.steady_tolerance = {:g} over {:g} of flow "
                       "time), at most t = {:g}\n", *sc.steady_tolerance, sc.steady_window,
                       sc.t_end);
  if (!rkc && !sc.dt && dt < dt19)
    out << fmt::format("capsule: dt = {:.4g}: the Eq. 19 default {:.4g} scaled by the "
                       "spectral radii at t = 0, Hooke membrane {:.4g} / this wall {:.4g}\n",
                       dt, dt19, rho_hooke, rho0);

  {
    // The cost before it is spent (issue 20: a run whose one step takes ten minutes
    // said nothing). Seconds per evaluation from the planner's cost model, memory from
    // the measured peak resident size (docs/robustness.md: ~100 MB + 1.1 KB per node
    // for the membrane, 23 KB per node for the shell's director factorization).
    const double spe = predicted_seconds_per_evaluation(sc.wall, m.order == 2 ? "p2" : "p1", nn);
    const double evals_per_step = sc.scheme == "heun" ? 2 : sc.scheme == "rkc" ? 3 : 1;
    const double mem_gb = (100e6 + nn * (sc.wall == "shell" ? 23.4e3 : 1.1e3)) / 1e9;
    const double ram_gb = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE)) / 1e9;
    const double total = adaptive ? NAN : spe * evals_per_step * double(nsteps);
    const bool large = spe > 30 || total > 3600 || mem_gb > 0.5 * ram_gb;
    if (std::isfinite(spe) && large)
      out << fmt::format(
          "capsule: warning: a large run: ~{} per velocity evaluation{} (the planner's cost "
          "model, data/plan_model.json, for {} nodes on this machine), ~{:.2g} GB of memory "
          "of {:.3g} GB{}; SIGINT/SIGTERM stop it after the current step, a second signal "
          "at once\n",
          spe < 120 ? fmt::format("{:.3g} s", spe) : fmt::format("{:.3g} min", spe / 60),
          std::isfinite(total) ? fmt::format(", {:.3g} h for the {} steps", total / 3600, nsteps)
                               : std::string(" (RKC: at least 16 steps of several evaluations)"),
          nn, mem_gb, ram_gb,
          mem_gb > ram_gb ? ": more than this machine has, it will swap or be killed" : "");
  }
  out.flush(); // the first line shows at once in a log file
  // A failed write (full disk, I/O error) stops the run after the step, on every rank;
  // the files written before stay intact.
  std::string output_error;
  auto guarded = [&](auto&& write)
  {
    try
    {
      write();
    }
    catch (const io::OutputError& e)
    {
      if (output_error.empty())
        output_error = e.what();
    }
  };
  std::vector<double> x = m.x, xn(3 * nn), v0(3 * nn), vn(3 * nn);
  const auto shape0 = geometry::inertia_ellipsoid(x, m.triangles, m.order);
  auto shape = shape0;
  if (!resume)
    guarded([&] { monitor.history(0.0, shape); });

  double t = 0, h_next = adaptive ? std::min(sc.t_end, 1e-2) : dt;
  std::string failure;
  bool drift = false; // the failure is a slow volume drift, not an instability
  // Flow time of the first accepted step whose wall solve ended on a saddle of the
  // shell's director energy (negative pivots of its condensed Hessian); -1: none.
  double first_saddle_t = -1;
  double last_dv_step = 0;
  std::size_t step = 0;
  bool have_v0 = false; // v0 = f(x) already (the last step's end velocity)
  int stop_signal = 0;   // SIGINT/SIGTERM received: stop after the step
  bool output_failed = false;
  // The recent (t, D12, Theta) for the steady-state test and the final "is it steady"
  // check: the last max(1, stop.steady_window) of flow time.
  std::deque<std::array<double, 3>> recent{{t, shape.D12, shape.theta}};
  const double recent_span = std::max(1.0, sc.steady_window);
  bool stopped_steady = false;
  double seconds_before_loop = 0, seconds_before_run = 0; // of the parts before a resume
  if (resume)
  {
    // The state after the checkpoint's step, bit for bit.
    const auto& md = ck.meta;
    auto arr = [&](const std::string& k) -> std::vector<double>&
    {
      auto it = ck.arrays.find(k);
      if (it == ck.arrays.end() || it->second.size() != 3 * nn)
        throw io::CheckpointError("the checkpoint in '" + out_dir + "' has no valid '" + k + "'");
      return it->second;
    };
    x = arr("driver_x");
    t = md.at("t").get<double>();
    step = md.at("step").get<std::size_t>();
    h_next = md.at("h_next").get<double>();
    have_v0 = md.at("have_v0").get<bool>();
    if (have_v0)
      v0 = arr("driver_v0");
    velocity.q = arr("driver_q");
    velocity.evaluations = md.at("evaluations").get<long>();
    velocity.t_wall = md.at("seconds_wall_model").get<double>();
    velocity.t_fluid = md.at("seconds_fluid").get<double>();
    first_saddle_t = md.value("first_saddle_t", -1.0);
    // Timings of the parts before: a resumed run's summary adds them up (issue 20).
    seconds_before_loop = md.value("seconds_loop", 0.0);
    seconds_before_run = md.value("seconds_run", 0.0);
    integrator->restore_state(ck.arrays);
    wall.restore_state(ck.arrays);
    shape = geometry::inertia_ellipsoid(x, m.triangles, m.order);
    recent.clear();
    if (auto it = ck.arrays.find("driver_recent"); it != ck.arrays.end())
      for (std::size_t k = 0; k + 2 < it->second.size(); k += 3)
        recent.push_back({it->second[k], it->second[k + 1], it->second[k + 2]});
    out << fmt::format("capsule: resumed from the checkpoint at t = {:.6g} (step {}) in {}/checkpoint\n",
                       t, step, out_dir);
  }
  // Checkpoints: every output.checkpoint_interval of flow time, every
  // output.checkpoint_minutes of wall-clock time, and on SIGINT/SIGTERM.
  double t_last_checkpoint = t;
  auto clock_last_checkpoint = clock::now();
  auto t_loop0 = clock::now();
  long checkpoints_written = 0;
  auto write_checkpoint = [&]
  {
    io::CheckpointData d;
    d.meta["identity"] = identity;
    d.meta["scene_file"] = sc.file.empty() ? std::string()
                                           : std::filesystem::absolute(sc.file).string();
    d.meta["overrides"] = sc.overrides;
    d.meta["t"] = t;
    d.meta["step"] = step;
    d.meta["h_next"] = h_next;
    d.meta["have_v0"] = have_v0;
    d.meta["evaluations"] = velocity.evaluations;
    d.meta["seconds_wall_model"] = velocity.t_wall;
    d.meta["seconds_fluid"] = velocity.t_fluid;
    d.meta["seconds_loop"] = seconds_before_loop + seconds_since(t_loop0);
    d.meta["seconds_run"] = seconds_before_run + seconds_since(t_start);
    d.meta["output"] = monitor.state();
    d.meta["first_saddle_t"] = first_saddle_t;
    d.meta["output"]["t"] = t;
    d.arrays["driver_x"] = x;
    for (const auto& r : recent)
      d.arrays["driver_recent"].insert(d.arrays["driver_recent"].end(), r.begin(), r.end());
    d.arrays["driver_q"] = velocity.q;
    if (have_v0)
      d.arrays["driver_v0"] = v0;
    for (auto& [k, v] : integrator->state())
      d.arrays[k] = std::move(v);
    for (auto& [k, v] : wall.state())
      d.arrays[k] = std::move(v);
    io::write_checkpoint(out_dir, static_cast<long>(step), d);
    t_last_checkpoint = t;
    clock_last_checkpoint = clock::now();
    ++checkpoints_written;
  };
  StopSignals signals;
  io::ProgressBar bar(1000, progress && root);
  t_loop0 = clock::now();
  for (;;)
  {
    if (adaptive ? t >= sc.t_end * (1 - 1e-12) : step >= nsteps)
      break;
    velocity.reset();
    time::StepResult res;
    double h = 0;
    try
    {
      if (!have_v0)
        velocity(x, v0);
      if (monitor.frame_due(t))
      {
        const auto tensions = wall.principal_tensions(); // collective
        guarded([&] { monitor.frame(t, x, velocity.q, tensions, shape); });
      }
      if (adaptive)
      {
        // Land on t_end and on the field-frame times.
        h = std::min(h_next, sc.t_end - t);
        const double tf = monitor.next_frame_time() - t;
        if (tf > 1e-12 * sc.t_end)
          h = std::min(h, tf);
      }
      else
        h = std::min(dt, sc.t_end - t);
      res = integrator->step(h, x, v0, xn, vn, std::ref(velocity));
    }
    catch (const time::EvaluationFailure& e)
    {
      failure = e.what();
      break;
    }
    auto sn = geometry::inertia_ellipsoid(xn, m.triangles, m.order);
    const double dv = sn.volume / shape0.volume - 1, ar = sn.area / shape0.area;
    if (!std::isfinite(sn.volume) || !std::isfinite(sn.area))
      failure = "the velocity or positions are no longer finite";
    else if (velocity.vmax > 20 * std::max(velocity.umax, flow->rate() * ell))
      failure = fmt::format("a node moves at {:.3g} ell*rate, far above the flow speed",
                            velocity.vmax);
    else if (std::abs(dv) > sc.max_volume_change)
    {
      failure = fmt::format("the volume changed by {:.2f}% (stop.max_volume_change = {})",
                            100 * dv, sc.max_volume_change);
      // A slow, smooth drift (the last step made under 1 % of the change, nodes at the
      // flow's speed) is the discretization's volume error, not an instability.
      last_dv_step = std::abs(sn.volume - shape.volume) / shape0.volume;
      drift = last_dv_step < 0.01 * std::abs(dv)
              && velocity.vmax < 3 * std::max(velocity.umax, flow->rate() * ell);
    }
    else if (ar > sc.max_area_ratio || ar < 1.0 / sc.max_area_ratio)
      failure = fmt::format("the area ratio reached {:.3f} (stop.max_area_ratio = {})", ar,
                            sc.max_area_ratio);
    if (!failure.empty())
      break;
    wall.accept();
    x.swap(xn);
    t += res.h;
    if (first_saddle_t < 0 && sc.wall == "shell")
    {
      const auto dg = wall.diagnostics();
      if (auto it = dg.find("shell_saddle_factorizations"); it != dg.end() && it->second > 0)
        first_saddle_t = t;
    }
    shape = sn;
    ++step;
    have_v0 = res.end_velocity;
    if (have_v0)
      v0.swap(vn);
    if (adaptive)
    {
      // A step shortened to land on a frame or t_end keeps the controller's proposal.
      const bool clipped = h < h_next, reduced = res.h < h;
      h_next = clipped && !reduced ? std::max(res.h_next, h_next) : res.h_next;
    }
    guarded([&] { monitor.history(t, shape); });
    recent.push_back({t, shape.D12, shape.theta});
    while (recent.size() > 2 && recent[1][0] <= t - recent_span)
      recent.pop_front();
    if (sc.steady_tolerance && t >= sc.steady_window && recent.front()[0] <= t - sc.steady_window)
    {
      double dlo = INFINITY, dhi = -INFINITY, tlo = INFINITY, thi = -INFINITY;
      for (const auto& r : recent)
        if (r[0] >= t - sc.steady_window - 1e-12)
          dlo = std::min(dlo, r[1]), dhi = std::max(dhi, r[1]), tlo = std::min(tlo, r[2]),
          thi = std::max(thi, r[2]);
      stopped_steady = dhi - dlo <= *sc.steady_tolerance * std::abs(shape.D12)
                       && thi - tlo <= *sc.steady_tolerance * M_PI;
    }
    bar.update(static_cast<std::size_t>(1000 * std::min(1.0, t / sc.t_end)),
               fmt::format("t={:.3f} D12={:.4f}", t, shape.D12));
    // A stop signal or a failed write ends the run after this step, on every rank at
    // the same step.
    const bool clock_due = sc.checkpoint_minutes > 0
                           && seconds_since(clock_last_checkpoint) >= 60 * sc.checkpoint_minutes;
    int flags[3] = {static_cast<int>(received_signal), output_error.empty() ? 0 : 1,
                    clock_due ? 1 : 0};
    if (nranks > 1)
      MPI_Allreduce(MPI_IN_PLACE, flags, 3, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    stop_signal = flags[0];
    output_failed = flags[1] != 0;
    const bool finished = adaptive ? t >= sc.t_end * (1 - 1e-12) : step >= nsteps;
    if (!output_failed && !finished
        && (stop_signal || flags[2]
            || (sc.checkpoint_interval && t >= t_last_checkpoint + *sc.checkpoint_interval - 1e-12)))
    {
      guarded(write_checkpoint);
      int f = output_error.empty() ? 0 : 1;
      if (nranks > 1)
        MPI_Allreduce(MPI_IN_PLACE, &f, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
      output_failed = f != 0;
    }
    if (stop_signal || output_failed || stopped_steady)
      break;
  }
  bar.finish();
  // Cumulative over every part of a resumed run, like the fluid and wall seconds.
  const double t_loop_part = seconds_since(t_loop0);
  const double t_loop = seconds_before_loop + t_loop_part;
  // Final frame: the state at t_end, or the last good state of a run that blew up.
  if (sc.fields && monitor.last_frame_time() != t)
  {
    try
    {
      if (!have_v0)
        wall.load(x, velocity.q);
      const auto tensions = wall.principal_tensions();
      if (!output_failed)
        guarded([&] { monitor.frame(t, x, velocity.q, tensions, shape); });
    }
    catch (const std::runtime_error& e)
    {
      // The wall state did not survive the failed step: keep the frames written so far.
      out << "capsule: no final field frame (" << e.what() << ")\n";
    }
  }
  if (!output_failed)
    guarded([&] { monitor.final_profiles(x, shape); });

  const double wall_seconds_part = seconds_since(t_start);
  const double wall_seconds = seconds_before_run + wall_seconds_part;
  const double work = velocity.t_wall + velocity.t_fluid;
  nlohmann::json j;
  // A run "until steady" that reached time.t_max unsettled did not do what was asked
  // (issue 20: it said ok).
  const bool unsettled = sc.until_steady && !stopped_steady && failure.empty()
                         && !output_failed && !stop_signal;
  j["status"] = !failure.empty() ? (drift ? "volume_drift" : "unstable")
                : output_failed   ? "output_error"
                : stop_signal     ? "interrupted"
                : unsettled       ? "not_steady"
                                  : "ok";
  if (output_failed && root)
    j["message"] = output_error;
  if (stop_signal)
    j["signal"] = stop_signal == SIGINT ? "SIGINT" : "SIGTERM";
  if (resume)
    j["resumed_from_step"] = ck.meta.at("step");
  j["checkpoints_written"] = checkpoints_written;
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
    for (std::size_t i = 0; i < nn; ++i)
    {
      const double r = std::hypot(x[3 * i] - shape.centroid[0], x[3 * i + 1] - shape.centroid[1],
                                  x[3 * i + 2] - shape.centroid[2]);
      rmin = std::min(rmin, r), rmax = std::max(rmax, r);
    }
    j["D_radii"] = (rmax - rmin) / (rmax + rmin);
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
  for (const auto& [k, v] : integrator->statistics())
    j[k] = v;
  j["evaluations"] = velocity.evaluations;
  j["flow"] = flow->name();
  j["n_elements"] = m.num_triangles();
  j["n_nodes"] = nn;
  j["mesh"] = m.source;
  j["radius"] = ell;
  j["dx_over_ell"] = dx / ell;
  j["element"] = m.order == 2 ? "p2" : "p1";
  j["wall"] = sc.wall;
  if (scene_in.wall == "auto")
  {
    j["wall_choice"] = {{"requested", "auto"}, {"wall", choice.wall}, {"reason", choice.reason}};
    if (choice.bending_effect >= 0)
      j["wall_choice"]["bending_effect_estimate"] = choice.bending_effect;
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
  j["loop_seconds"] = t_loop; // the time loop: fluid + wall + the rest (shape, output)
  if (resume)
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
  j["mpi_ranks"] = nranks;
  j["omp_threads"] = omp_get_max_threads();
  j["volume_rel_change"] = shape.volume / shape0.volume - 1;
  j["area_rel_change"] = shape.area / shape0.area - 1;
  // Where the model or the run may not give what the user wants (issue 11).
  std::vector<std::string> warnings;
  if (stopped_steady)
    j["stopped"] = fmt::format("steady: D12 and Theta settled to stop.steady_tolerance = {:g} "
                               "over the last {:g} of flow time", *sc.steady_tolerance,
                               sc.steady_window);
  if (failure.empty() && recent.size() > 1 && recent.front()[0] <= t - 1 + 1e-9)
  {
    // The change of D12 over the last unit of flow time (from the last entry at or
    // before t - 1).
    double d_ago = recent.front()[1];
    for (const auto& r : recent)
      if (r[0] <= t - 1 + 1e-9)
        d_ago = r[1];
    const double dD = shape.D12 - d_ago;
    j["D12_change_last_unit_time"] = dD;
    if (!stopped_steady && !unsettled && std::abs(dD) > 1e-3 * std::abs(shape.D12))
      warnings.push_back(fmt::format(
          "not steady: D12 changed by {:+.2g} ({:+.2g} %) over the last unit of flow time; "
          "run longer (time.t_end) or set stop.steady_tolerance", dD, 100 * dD / shape.D12));
  }
  if (sc.until_steady && sc.steady_tolerance && failure.empty())
  {
    // The ranges of D12 (relative) and Theta (over pi) in the last stop.steady_window:
    // what the steady stop compares with stop.steady_tolerance.
    double dlo = INFINITY, dhi = -INFINITY, tlo = INFINITY, thi = -INFINITY;
    for (const auto& r : recent)
      if (r[0] >= t - sc.steady_window - 1e-12)
        dlo = std::min(dlo, r[1]), dhi = std::max(dhi, r[1]), tlo = std::min(tlo, r[2]),
        thi = std::max(thi, r[2]);
    const bool window_covered = !recent.empty() && recent.front()[0] <= t - sc.steady_window + 1e-12;
    const double dr = (dhi - dlo) / std::abs(shape.D12), tr = (thi - tlo) / M_PI;
    if (window_covered)
    {
      j["steady_window_D12_range"] = dr;
      j["steady_window_theta_range_over_pi"] = tr;
    }
    if (unsettled)
      warnings.push_back(fmt::format(
          "not steady: time.t_max = {:g} was reached before D12 and Theta settled to "
          "stop.steady_tolerance = {:g} over stop.steady_window = {:g}{}; the values are not "
          "the steady ones: raise time.t_max",
          sc.t_end, *sc.steady_tolerance, sc.steady_window,
          window_covered ? fmt::format(" (over the last window D12 ranged over {:.2g} of "
                                       "itself, Theta over {:.2g} pi)", dr, tr)
                         : std::string()));
  }
  if (failure.empty() && !output_failed)
  {
    // Compressive tensions: a membrane has no bending stiffness and buckles at the mesh
    // scale where the smaller principal tension is negative (Lac et al. 2004).
    std::vector<double> tens;
    try
    {
      tens = wall.principal_tensions(); // collective, at the last load
    }
    catch (const std::exception&)
    {
    }
    if (tens.size() == 2 * m.num_triangles())
    {
      double area = 0, comp = 0, tmin = INFINITY;
      for (std::size_t e = 0; e < m.num_triangles(); ++e)
      {
        const auto* tr = &m.triangles[m.nodes_per_triangle() * e]; // its flat vertex triangle
        double a[3], b[3];
        for (int k = 0; k < 3; ++k)
          a[k] = x[3 * tr[1] + k] - x[3 * tr[0] + k], b[k] = x[3 * tr[2] + k] - x[3 * tr[0] + k];
        const double c0 = a[1] * b[2] - a[2] * b[1], c1 = a[2] * b[0] - a[0] * b[2],
                     c2 = a[0] * b[1] - a[1] * b[0];
        const double A = 0.5 * std::sqrt(c0 * c0 + c1 * c1 + c2 * c2);
        area += A;
        const double t2 = tens[2 * e + 1] / wp.G_s;
        tmin = std::min(tmin, t2);
        if (t2 < -1e-3)
          comp += A;
      }
      j["compressed_area_fraction"] = comp / area;
      j["min_tension_over_Gs"] = tmin;
      if (comp > 0.01 * area && sc.wall == "membrane")
        warnings.push_back(fmt::format(
            "compressive tensions on {:.0f} % of the wall (smallest principal tension {:.2g} "
            "G_s): a membrane has no bending stiffness and buckles there at the mesh scale "
            "(Lac et al. 2004), which changes D12 and Theta; use capsule.wall = \"shell\" "
            "with the wall's thickness (its wrinkles have lambda_e ~ 2.5 sqrt(alpha) ell, "
            "Eq. 28)",
            100 * comp / area, tmin));
      if (comp > 0.01 * area && sc.wall == "shell" && sc.thickness)
      {
        const double lam = 2.5 * std::sqrt(*sc.thickness) * ell; // Eq. 28
        // Measured (docs/wrinkles.md, Fig. 9 series at alpha = 0.01): lambda_e is within
        // 2 % of the finest mesh at 3.7 dx per wavelength, 14 % off at 3.4, 50 % at 2.8.
        if (lam < 4 * dx)
          warnings.push_back(fmt::format(
              "compressive tensions on {:.0f} % of the wall: wrinkles of lambda_e ~ {:.3g} "
              "ell (Eq. 28, alpha = {:g}) are expected, under 4 dx = {:.3g} ell of this "
              "mesh: they are not resolved (their wavelength is set by the mesh, Fig. 9 of "
              "docs/wrinkles.md); refine the mesh for wrinkle results",
              100 * comp / area, lam / ell, *sc.thickness, 4 * dx / ell));
      }
    }
  }
  {
    // Mesh-scale buckling: the second difference of the normal umbrella offsets grows
    // from the reference mesh's own level (valence defects, flat facets) when a
    // compressed membrane buckles at the mesh scale (geometry/mesh_roughness.h).
    const int npt = static_cast<int>(m.nodes_per_triangle());
    const double r0 = geometry::mesh_roughness(m.x, m.triangles, npt);
    const double ax[3] = {shape.L1, shape.L2, shape.L3};
    const auto xs = geometry::project_on_ellipsoid(x, shape.centroid.data(), ax, shape.theta);
    const double r1 = geometry::mesh_roughness_excess(x, xs, m.triangles, npt);
    j["mesh_roughness"] = r1;
    j["mesh_roughness_t0"] = r0;
    const double r_ref = std::max(r0, kBucklingRoughnessFloor);
    if (failure.empty() && sc.wall == "membrane" && r1 > kBucklingRoughness * r_ref)
      warnings.push_back(fmt::format(
          "mesh-scale buckling: the wall's mesh-scale roughness grew to {:.2g} of the edge "
          "length ({:.1f}x {}, threshold {:g}x): the membrane has "
          "wrinkled at the mesh scale, so D12 and Theta depend on the mesh; use "
          "capsule.wall = \"shell\" with the wall's thickness (wrinkles of lambda_e ~ 2.5 "
          "sqrt(alpha) ell, Eq. 28, against dx = {:.3g} ell here)",
          r1, r1 / r_ref,
          r0 >= kBucklingRoughnessFloor
              ? std::string("the undeformed mesh's")
              : fmt::format("the floor {:g}, the undeformed mesh's own being {:.2g}",
                            kBucklingRoughnessFloor, r0),
          kBucklingRoughness, dx / ell));
  }
  {
    // Volume drift: a Stokes capsule keeps its volume; the discretization does not
    // exactly (flat triangles, first-order time steps). Above 1 % the shape (D12 of an
    // inflated or deflated capsule) is no longer the one of the scene's capsule.
    const double dv = shape.volume / shape0.volume - 1;
    if (failure.empty() && std::abs(dv) > 0.01)
      warnings.push_back(fmt::format(
          "the volume changed by {:+.2f} % (a Stokes capsule keeps it): D12 and Theta are "
          "those of a {} capsule; refine the mesh (or capsule.element = \"p2\"), reduce "
          "the time error, or stop earlier",
          100 * dv, dv > 0 ? "swollen" : "shrunken"));
  }
  std::string saddle_message;
  if (first_saddle_t >= 0)
  {
    // The director field solved for at fixed mid-surface was a saddle of the wall's
    // energy: not unique, so the velocity is not a smooth function of the positions and
    // adaptive steps shrink (docs/wrinkles.md, "Locking").
    j["first_saddle_t"] = first_saddle_t;
    saddle_message = fmt::format(
        "from t = {:.4g} on, the shell's director equilibrium was a saddle of the wall "
        "energy, not a minimum (up to {:g} negative eigenvalues of the condensed director "
        "Hessian): the directors at fixed mid-surface are not unique there, so the "
        "velocity need not be a smooth function of the positions and adaptive time steps "
        "can shrink without end{}. Measured (docs/wrinkles.md) with capsule.shell_tying = "
        "\"duran_liberman\" at alpha = 0.005: saddles with 3.0 elements per Eq. 28 "
        "wavelength lambda_e = 2.5 sqrt(alpha) ell, none with 4.7, and none with MITC3 on "
        "the same run: refine the mesh to dx <= lambda_e / 4.7 = {:.3g} ell (here dx = "
        "{:.3g} ell) or use shell_tying = \"mitc3\"",
        first_saddle_t, wall.diagnostics().at("shell_negative_pivots_max"),
        failure.empty() ? "" : " (the likely cause of this run's failure)",
        2.5 * std::sqrt(sc.thickness.value_or(0.0)) / 4.7, dx / ell);
    warnings.push_back(saddle_message);
  }
  j["warnings"] = warnings;
  if (root)
    guarded([&]
            { io::write_json_atomically((std::filesystem::path(out_dir) / "summary.json").string(), j); });
  // A completed run needs no checkpoint (a stopped or failed one keeps its last).
  if ((j["status"] == "ok" || j["status"] == "not_steady") && output_error.empty())
    io::remove_checkpoint(out_dir);
  if (!output_error.empty() && !output_failed && root)
    output_failed = true; // the final writes failed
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
        100 * last_dv_step, out_dir);
    return ExitCode::unstable;
  }
  if (!failure.empty())
  {
    err << fmt::format("capsule: the run went unstable at t = {:.4g} (step {}): {}.\n", t,
                       step + 1, failure);
    if (!saddle_message.empty())
      err << "  Why: " << saddle_message << ".\n";
    else if (adaptive)
      err << fmt::format("  RKC chose its steps for time.tolerance = {:.3g} and its stages for "
                         "the spectral radius {:.4g}.\n  Try a smaller time.tolerance (e.g. "
                         "{:.3g}).\n",
                         sc.tolerance, rkc->spectral_radius(), sc.tolerance / 10);
    else if (rkc)
      err << fmt::format("  RKC took the fixed time.dt = {:.4g} with stages for the spectral "
                         "radius {:.4g}.\n  Try time.dt = {:.3g} (or leave time.dt unset "
                         "for error control).\n",
                         dt, rkc->spectral_radius(), dt / 4);
    else
    {
      err << fmt::format(
          "  {} is stable only for dt < ~{} dx Ca_s / (ell (1 + Ca_s)) = {:.3g} "
          "(Eq. 19, measured for the Hooke membrane); here dt = {:.4g}.\n",
          scheme_title(sc.scheme), time::eq19_constant,
          time::stability_time_step(dx, ell, wp.Ca_s, g), dt);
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
                       checkpoints_written ? fmt::format(", and its checkpoint continues "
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
                     shape.area / shape0.area - 1, wall_seconds, step ? work / step : 0.0);
  return ExitCode::ok;
}

} // namespace capsule::driver
