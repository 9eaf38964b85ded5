#include "driver/run_setup.h"

#include "wall/membrane_law_registry.h"

#include "flow/flow_factory.h"
#include "fluid/plane_wall.h"
#include "geometry/winding_number.h"
#include "mesh/element.h"
#include "mesh/initial_shape.h"
#include "mesh/mesh_source.h"
#include "time/integrator_factory.h"
#include "time/spectral_radius.h"
#include "time/time_step.h"
#include "wall/wall_kinds.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <mpi.h>

namespace capsule::driver
{
double default_correction_blend(const io::Scene& sc)
{
  if (sc.correction_blend)
    return *sc.correction_blend;
  // Measured (docs/prestress.md): the hard switch makes RKC's step control underflow at
  // strong elastic loads (inflation 1.05 at Ca_s 0.01 at tolerance 1e-5; a spheroid:2
  // start at Ca_s 0.01 at 1e-4); a band of 0.1 removes both, for ~4 % per evaluation.
  return time::integrator_kind(sc.scheme).error_controlled && !sc.dt ? 0.1 : 0.0;
}

namespace
{
fluid::FarFieldChoice far_field_choice(const io::Scene& sc, const mesh::SurfaceMesh& m)
{
  const double points = fluid::far_points_per_triangle(fluid::far_rule_from_string(sc.far_rule));
  try
  {
    return fluid::choose_far_field(sc.far_field, sc.treecode_degree, sc.treecode_theta,
                                   m.num_nodes(), m.num_triangles(), m.order, points);
  }
  catch (const std::invalid_argument& e)
  {
    throw io::SceneError(std::string("fluid.far_field: ") + e.what());
  }
}

fluid::StokesletOptions fluid_options(const io::Scene& sc, const fluid::FarFieldChoice& ff)
{
  fluid::StokesletOptions fopt;
  fopt.far_field = ff.method;
  fopt.treecode.degree = ff.degree > 0 ? ff.degree : fopt.treecode.degree;
  fopt.treecode.theta = ff.theta;
  fopt.near_factor = sc.near_factor;
  fopt.singular_points = sc.singular_points;
  fopt.far_rule = fluid::far_rule_from_string(sc.far_rule);
  fopt.correction_factor = sc.correction_factor;
  fopt.correction_blend = default_correction_blend(sc);
  return fopt;
}

/// @p m moved by capsule.position (in ell), so that the reference shape sits where the
/// capsule starts (the fields' displacement has no offset); untouched at the default.
mesh::SurfaceMesh moved(mesh::SurfaceMesh m, const io::Scene& sc)
{
  if (sc.position != std::array<double, 3>{0, 0, 0})
    for (std::size_t i = 0; i < m.x.size(); ++i)
      m.x[i] += sc.position[i % 3] * sc.radius;
  return m;
}

/// @p x (one capsule's positions) with capsule.pair as two copies at -/+ pair/2 (in ell),
/// the first capsule's first; without it @p x as it is.
std::vector<double> paired_positions(const std::vector<double>& x, const io::Scene& sc)
{
  if (!sc.pair)
    return x;
  std::vector<double> out(2 * x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    const double half = 0.5 * (*sc.pair)[i % 3] * sc.radius;
    out[i] = x[i] - half;
    out[x.size() + i] = x[i] + half;
  }
  return out;
}

/// The reference mesh of every capsule: @p base, or with capsule.pair two copies of it at
/// -/+ pair/2 (refused if they overlap: a node of one inside the other).
mesh::SurfaceMesh paired(const mesh::SurfaceMesh& base, const io::Scene& sc)
{
  if (!sc.pair)
    return moved(base, sc);
  if (sc.steady_tolerance || sc.periodic_tolerance)
    throw io::SceneError("capsule.pair runs to a fixed time.t_end: stop.steady_tolerance and "
                         "stop.periodic_tolerance judge one capsule; leave them unset");
  if (sc.wall != "membrane")
    throw io::SceneError("capsule.pair is for membrane walls for now, and capsule.wall "
                         "resolved to \"" + sc.wall + "\": set capsule.wall = \"membrane\"");
  const auto x = paired_positions(base.x, sc);
  mesh::SurfaceMesh a = base, b = base;
  a.x.assign(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(base.x.size()));
  b.x.assign(x.begin() + static_cast<std::ptrdiff_t>(base.x.size()), x.end());
  for (const auto* p : {&a, &b})
  {
    const auto* other = p == &a ? &b : &a;
    // Only nodes inside the other capsule's bounding box can be inside it.
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (std::size_t i = 0; i < other->x.size(); ++i)
      lo[i % 3] = std::min(lo[i % 3], other->x[i]), hi[i % 3] = std::max(hi[i % 3], other->x[i]);
    for (std::size_t i = 0; i < p->num_nodes(); ++i)
      if (p->x[3 * i] >= lo[0] && p->x[3 * i] <= hi[0] && p->x[3 * i + 1] >= lo[1]
          && p->x[3 * i + 1] <= hi[1] && p->x[3 * i + 2] >= lo[2] && p->x[3 * i + 2] <= hi[2]
          && std::abs(geometry::winding_number(other->x, other->triangles, other->order,
                                             {p->x[3 * i], p->x[3 * i + 1], p->x[3 * i + 2]}))
          > 0.5)
        throw io::SceneError(fmt::format(
            "capsule.pair = [{}, {}, {}]: the two capsules overlap at the start (a node of "
            "capsule {} lies inside capsule {}): move them apart",
            (*sc.pair)[0], (*sc.pair)[1], (*sc.pair)[2], p == &a ? 1 : 2, p == &a ? 2 : 1));
  }
  auto u = mesh::disjoint_union({a, b});
  u.source = base.source + " (x2, capsule.pair)";
  return moved(u, sc);
}

/// @p x moved by capsule.position (in ell); with boundary.type = "plane" refused when a
/// node is not above the wall y = 0, naming how far below it is.
std::vector<double> placed(std::vector<double> x, const io::Scene& sc)
{
  // Untouched at the default (x + 0.0 would turn a -0.0 coordinate into +0.0: every
  // earlier run's fields stay bit for bit).
  if (sc.position != std::array<double, 3>{0, 0, 0})
    for (std::size_t i = 0; i + 2 < x.size(); i += 3)
      for (int d = 0; d < 3; ++d)
        x[i + d] += sc.position[d] * sc.radius;
  if (sc.boundary == "plane")
  {
    const double lowest = fluid::distance_to_wall(x, fluid::PlaneWall{1, 0.0});
    if (!(lowest > 0))
      throw io::SceneError(fmt::format(
          "boundary.type = \"plane\": the capsule starts across the wall y = 0 (its lowest "
          "node is at y = {:.4g} ell): raise capsule.position[1] above {:.4g}",
          lowest / sc.radius, sc.position[1] - lowest / sc.radius));
  }
  return x;
}
} // namespace

bool tension_at_rest(const io::Scene& sc)
{
  // The law on a small probe mesh (the stress-freeness of a law does not depend on the
  // mesh), at its reference shape, without bending: its largest principal tension.
  io::Scene probe = sc;
  probe.mesh = "icosphere:80", probe.element = "p1";
  probe.bending_modulus.reset(), probe.spontaneous_curvature = 0;
  const mesh::SurfaceMesh m = mesh::load_surface_mesh(probe.mesh, probe.radius, ".", 1);
  auto wall = wall::make_wall(probe, m);
  std::vector<double> q(m.x.size());
  wall->load(m.x, q);
  double t = 0;
  for (double v : wall->principal_tensions())
    t = std::max(t, std::abs(v));
  int mpi = 0;
  MPI_Initialized(&mpi);
  if (mpi)
    MPI_Allreduce(MPI_IN_PLACE, &t, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return t > 1e-6 * wall::wall_parameters(sc).G_s;
}

RunSetup::RunSetup(const io::Scene& scene)
    : requested(scene), sc(resolve_wall(scene, &choice)),
      base(mesh::oriented(mesh::load_surface_mesh(sc.mesh, sc.radius, sc.base_dir,
                                                  mesh::element_named(sc.element).order),
                          sc.orientation)),
      m(paired(base, sc)),
      x0(placed(paired_positions(mesh::initial_positions(base, {sc.initial_shape,
                                                                sc.initial_size == "area",
                                                                sc.inflation, sc.orientation},
                                                         sc.radius, sc.base_dir),
                                 sc),
                sc)),
      ell(sc.radius), wp(wall::wall_parameters(sc)), flow(flow::make_flow(sc.flow_type, {sc.gradient})),
      g(flow::shear_equivalent_factor(*flow)), wall(wall::make_wall(sc, m)),
      dx(mesh::table1_mesh_size(m)),
      fields_dt(sc.fields_interval ? *sc.fields_interval : sc.t_end / 40),
      far_field(far_field_choice(sc, m)), fopt(fluid_options(sc, far_field)), velocity{m, *wall, *flow, fopt, 1, mu, {}}
{
  // MPI: every rank holds the whole surface and time loop; a membrane is assembled on
  // the distributed DOLFINx mesh, a shell on every rank whole (capsule.shell_layout =
  // "replicated", the default) or distributed; the Stokeslet targets are split into
  // contiguous blocks and summed. Rank 0 alone writes.
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &nranks);
  {
    MPI_Comm node;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &node);
    MPI_Comm_size(node, &ranks_on_node);
    MPI_Comm_free(&node);
  }
  const std::size_t n = m.num_nodes();
  fopt.target_begin = n * rank / nranks;
  fopt.target_end = n * (rank + 1) / nranks;
  velocity.nranks = nranks;
  if (sc.boundary == "plane")
  {
    plane_wall = fluid::PlaneWall{1, 0.0};
    velocity.plane_wall = &*plane_wall;
    // The wall's share on the run's far rule (the vertex lumping has no interior points:
    // dunavant3), split near the wall (fluid::PlaneWallOptions).
    velocity.plane_wall_options.rule =
        fopt.far_rule == fluid::FarRule::vertex ? fluid::FarRule::dunavant3 : fopt.far_rule;
  }
  if (fopt.far_field == fluid::FarField::treecode)
    far_field_error = fluid::sampled_far_field_error(mesh::element(m.order).nodes_per_triangle,
                                                     m.x, m.triangles, fopt);
  tolerance.tolerance = sc.tolerance;
  if (time::integrator_kind(sc.scheme).error_controlled && !sc.dt
      && !sc.given.count("time.tolerance"))
    tolerance = default_time_tolerance(base.num_triangles(), m.order); // one capsule's mesh
  time::IntegratorInput in;
  in.tolerance = tolerance.tolerance, in.dt = sc.dt, in.spectral_refresh = sc.spectral_refresh;
  in.max_stages = sc.max_stages, in.stages = sc.stages, in.length_scale = sc.radius;
  integrator = time::make_integrator(sc.scheme, in);
  if (sc.viscosity_ratio != 1)
  {
    const bool controlled = time::integrator_kind(sc.scheme).error_controlled && !sc.dt;
    contrast = std::make_unique<ContrastSolver>(
        sc.viscosity_ratio, contrast_rtol(controlled, tolerance.tolerance), fopt, nranks,
        mesh::element(m.order).nodes_per_triangle);
    contrast->velocity_scale = ell;
    velocity.contrast = contrast.get();
  }
  // Two capsules: each keeps its own volume (the single layer's discrete flux grows with
  // their near interaction: -5 % of a capsule's volume after two icosphere:320 capsules
  // crossed in shear at Ca_s 0.1 with a gap of 0.4 dx, docs/two_surfaces.md).
  velocity.keep_volume = !contrast && (sc.keep_volume || sc.inflation != 1 || sc.pair
                                       || !mesh::is_reference_shape(sc.initial_shape)
                                       || (wall::wall_kind(sc.wall).membrane_law
                                           && tension_at_rest(sc)));
  if (sc.pair)
    velocity.surfaces = {capsule_triangles(0), capsule_triangles(1)};
  if (sc.contact_range)
  {
    // contact.strength is in G_s/ell: the traction of the membrane at unit strain.
    contact.range = *sc.contact_range * ell;
    contact.strength = sc.contact_strength * wp.G_s / ell;
    contact.surfaces = sc.pair ? velocity.surfaces
                               : std::vector<std::span<const std::int32_t>>{m.triangles};
    contact.wall = plane_wall ? &*plane_wall : nullptr;
    velocity.contact_load = &contact;
  }
  velocity.length_scale = ell;
  if (integrator->linearly_implicit())
  {
    linearization = std::make_unique<CapsuleLinearization>(velocity);
    velocity.last_evaluation_only = true;
    linearization->use_preconditioner = sc.preconditioner == "local";
    linearization->use_operator = sc.jacobian_fluid == "operator";
    linearization->jacobian_refresh = sc.jacobian_refresh;
    // J's far rule: the vertex rule (one source per node) on P1, whose far-field error
    // (~1e-3 of the velocity, tests/test_single_layer_operator.cpp) is far below what a
    // W-method's J may miss; P2 has no vertex rule and keeps the run's.
    linearization->jacobian_fopt = fopt;
    if (m.order == 1)
      linearization->jacobian_fopt.far_rule = fluid::FarRule::vertex;
    if (linearization->use_preconditioner && !wall::wall_kind(sc.wall).membrane_law)
    {
      // A shell's in-plane stiffness is that of the Hooke membrane of G_s = G h (nu = 1/2),
      // which dominates its mesh-scale stiffness for thin walls (bending ~ alpha^2 / dx^2
      // relative): that membrane's assembled tangent preconditions it.
      io::Scene hooke = sc;
      hooke.wall = "membrane", hooke.law = "hooke", hooke.law_parameters.clear();
      hooke.law_path.clear();
      hooke.bending_modulus.reset(), hooke.spontaneous_curvature = 0;
      hooke.Ca_s = wp.Ca_s, hooke.Ca_v.reset();
      hooke.inflation = 1, hooke.initial_shape.clear();
      preconditioner_wall = wall::make_wall(hooke, m);
      linearization->preconditioner_wall = preconditioner_wall.get();
    }
    integrator->set_linearization(linearization.get());
  }
  // Issue 40: the law's strongly elliptic range, watched at every accepted state.
  if (wall::wall_kind(sc.wall).membrane_law)
  {
    const std::string law = sc.law_path.empty() ? sc.law : sc.law_path;
    law_watch = std::make_unique<LawStabilityWatch>(wall::find_membrane_law(law), law,
                                                    sc.law_parameters, m);
  }
  step = choose_time_step(*this);
}

TimeStepChoice choose_time_step(const RunSetup& s)
{
  const io::Scene& sc = s.sc;
  const auto& m = s.m;
  // Error-controlled schemes (RKC, ROS2) choose their own steps.
  const bool controlled = time::integrator_kind(sc.scheme).error_controlled;
  TimeStepChoice c;
  // At the node spacing (six-node triangles: the nodes are dx/2 apart).
  c.dt19 = time::default_time_step(s.dx * mesh::element(m.order).node_spacing, s.ell, s.wp.Ca_s, s.g);
  auto spectral_radius_at_rest = [&](const io::Scene& probe_scene, const std::vector<double>& x)
  {
    auto probe_wall = wall::make_wall(probe_scene, m);
    CapsuleVelocity probe{m, *probe_wall, *s.flow, s.fopt, s.nranks, s.mu, {}};
    std::unique_ptr<ContrastSolver> probe_contrast;
    if (probe_scene.viscosity_ratio != 1)
    {
      probe_contrast = std::make_unique<ContrastSolver>(
          probe_scene.viscosity_ratio, s.contrast->rtol(), s.fopt, s.nranks,
          mesh::element(m.order).nodes_per_triangle);
      probe_contrast->velocity_scale = s.ell;
      probe.contrast = probe_contrast.get();
    }
    time::SpectralRadiusEstimator estimator(s.ell);
    std::vector<double> v(3 * m.num_nodes());
    probe(x, v);
    return estimator.estimate(x, v, std::ref(probe));
  };
  if (!sc.dt && !controlled)
  {
    c.dt = c.dt19;
    c.source = "Eq. 19 default";
    const bool stress_free_start = sc.inflation == 1 && mesh::is_reference_shape(sc.initial_shape);
    if (!(sc.wall == "membrane" && sc.law == "hooke" && sc.viscosity_ratio == 1 && stress_free_start
          && !sc.bending_modulus))
    {
      // The Hooke membrane at lambda = 1, started stress-free, is what Eq. 19 was measured
      // on; a stiffer law, a bending energy (stiffness ~ kappa/dx^3), a prestress or a
      // viscosity contrast that speeds the relaxation (lambda < 1) scales dt down.
      io::Scene hooke = sc;
      hooke.wall = "membrane", hooke.law = "hooke", hooke.law_parameters.clear();
      hooke.law_path.clear();
      hooke.bending_modulus.reset(), hooke.spontaneous_curvature = 0;
      hooke.viscosity_ratio = 1;
      hooke.Ca_s = s.wp.Ca_s, hooke.Ca_v.reset();
      hooke.inflation = 1, hooke.initial_shape.clear();
      c.rho_hooke = spectral_radius_at_rest(hooke, m.x);
      c.rho0 = spectral_radius_at_rest(sc, s.x0);
      // The power-iteration estimates scatter by ~1 %; within 10 % the wall counts as
      // no stiffer than the Hooke membrane that Eq. 19 was measured on.
      c.dt_rho = c.dt19 * 1.1 * c.rho_hooke / c.rho0;
      if (c.dt_rho < c.dt)
        c.dt = c.dt_rho, c.source = "Eq. 19 default scaled by the spectral radius";
    }
  }
  else if (sc.dt)
    c.dt = *sc.dt;
  const bool adaptive = s.integrator->adaptive();
  if (!adaptive && !(sc.t_end / c.dt <= sc.max_steps))
    throw io::SceneError(fmt::format(
        "{}: the default dt = {:.3g} (from {}) makes {:.3g} steps to time.t_end = {}, more "
        "than time.max_steps = {:.3g}: check flow.Ca_s and the mesh, or raise time.max_steps",
        sc.file.empty() ? "scene" : sc.file, c.dt, c.source, sc.t_end / c.dt, sc.t_end,
        sc.max_steps));
  c.nsteps = adaptive ? std::size_t(0)
                      : static_cast<std::size_t>(std::ceil(sc.t_end / c.dt - 1e-9));
  return c;
}

} // namespace capsule::driver
