// What a run is made of, built from its scene before any output is written: the model
// (capsule.wall = "auto" resolved), the mesh, the flow, the wall, the fluid options with
// this MPI rank's block of targets, and the time step.
#pragma once

#include "driver/capsule_linearization.h"
#include "driver/capsule_velocity.h"
#include "driver/law_stability_watch.h"
#include "driver/model_choice.h"
#include "driver/tolerance_choice.h"
#include "flow/background_flow.h"
#include "fluid/far_field_choice.h"
#include "fluid/plane_wall.h"
#include "fluid/stokeslet.h"
#include "io/scene.h"
#include "mesh/surface_mesh.h"
#include "time/integrator.h"
#include "wall/wall_factory.h"
#include "wall/wall_model.h"

#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <string>

namespace capsule::driver
{

/// The time step of a run and where it came from.
struct TimeStepChoice
{
  double dt = 0;               ///< fixed step (RKC with error control: 0)
  std::string source = "scene"; ///< "scene", "Eq. 19 default", "... scaled by the spectral radius"
  double dt19 = 0;             ///< the Eq. 19 default (half the measured bound)
  double dt_rho = INFINITY;    ///< Eq. 19 scaled by rho_Hooke / rho_wall (if probed)
  double rho0 = 0;             ///< spectral radius at rest of this wall (0: not probed)
  double rho_hooke = 0;        ///< the same for the Hooke membrane at this Ca_s
  std::size_t nsteps = 0;      ///< fixed steps to t_end (adaptive: 0)
};

/// The blend band of the near corrections (fluid::StokesletOptions::correction_blend):
/// fluid.correction_blend if given, else 0.1 for an error-controlled time.scheme without
/// time.dt and 0 (the hard switch, every earlier fixed-step result bit for bit) otherwise.
double default_correction_blend(const io::Scene& sc);

/// True when the membrane law of @p sc is not stress-free at its reference shape (a
/// tension at rest: a drop's interfacial tension, forms/laws/surface_tension.py): probed
/// on icosphere:80 without bending, largest principal tension above 1e-6 G_s (collective
/// under MPI). Such a wall loads the fluid at rest, and the single layer's discrete
/// volume flux then grows with the load, as for a prestressed capsule, so the run keeps
/// the volume (issue 36: P1 icosphere:1280 at lambda = 1 lost 5 % by t = 2.5).
bool tension_at_rest(const io::Scene& sc);

/// Everything a run needs from its scene; every input error is raised while building it.
/// Not copyable or movable: the velocity holds references into it.
struct RunSetup
{
  /// Resolve @p scene (capsule.wall = "auto"), load the mesh, build flow, wall, fluid
  /// options and integrator, split the Stokeslet targets over the MPI ranks, and choose
  /// the time step (choose_time_step). Throws on bad input (mesh, law, parameters, a
  /// default step count above time.max_steps).
  explicit RunSetup(const io::Scene& scene);
  RunSetup(const RunSetup&) = delete;
  RunSetup& operator=(const RunSetup&) = delete;

  const io::Scene& requested; ///< the scene as given (capsule.wall may be "auto")
  ModelChoice choice;         ///< why capsule.wall = "auto" chose what it chose
  const io::Scene sc;         ///< the scene with the wall resolved
  /// One capsule's reference mesh (capsule.mesh, turned by capsule.orientation).
  const mesh::SurfaceMesh base;
  /// The reference (stress-free) mesh of every capsule: base, or with capsule.pair two
  /// copies of it at -/+ pair/2 (mesh::disjoint_union; the first capsule's nodes and
  /// triangles first).
  const mesh::SurfaceMesh m;
  /// Capsules in m (1, or 2 with capsule.pair).
  std::size_t capsules() const { return m.num_triangles() / base.num_triangles(); }
  /// The triangles (node indices into m) of capsule @p k: its shape measures are
  /// geometry::inertia_ellipsoid(x, capsule_triangles(k), m.order).
  std::span<const std::int32_t> capsule_triangles(std::size_t k) const
  {
    const std::size_t n = base.triangles.size();
    return std::span<const std::int32_t>(m.triangles).subspan(k * n, n);
  }
  /// The node positions at t = 0 (capsule.initial_shape, capsule.inflation; by default
  /// m.x): the same triangles as m.
  const std::vector<double> x0;
  const double ell, mu = 1.0;
  const wall::WallParameters wp;
  const std::unique_ptr<flow::BackgroundFlow> flow;
  const double g; ///< flow::shear_equivalent_factor
  std::unique_ptr<wall::WallModel> wall;
  const double dx;        ///< Table I mesh size
  const double fields_dt; ///< field frame interval
  /// The far-field summation (fluid.far_field; "auto" resolved from the mesh).
  const fluid::FarFieldChoice far_field;
  fluid::StokesletOptions fopt;
  /// The treecode's error on this mesh (fluid::sampled_far_field_error), -1 for the
  /// direct sum.
  double far_field_error = -1;
  int rank = 0, nranks = 1;
  /// MPI ranks on this rank's machine (MPI_COMM_TYPE_SHARED): each holds the whole
  /// surface, the fluid's trees and, for the shell, the whole wall.
  int ranks_on_node = 1;
  /// time.tolerance of an error-controlled scheme: the scene's, or when the scene leaves
  /// it unset, default_time_tolerance() of the mesh (the scheme's other runs: unused).
  ToleranceChoice tolerance;
  std::unique_ptr<time::Integrator> integrator;
  TimeStepChoice step;
  /// The double-layer solve of flow.viscosity_ratio != 1 (none at lambda = 1).
  std::unique_ptr<ContrastSolver> contrast;
  /// The no-slip plane of boundary.type = "plane" (none in unbounded fluid).
  std::optional<fluid::PlaneWall> plane_wall;
  /// The repulsion of contact.range (unused without it).
  ContactLoad contact;
  CapsuleVelocity velocity;
  /// J = L + M K of the velocity, for a linearly implicit time.scheme (else none).
  std::unique_ptr<CapsuleLinearization> linearization;
  /// The Hooke membrane of the wall's in-plane modulus whose tangent preconditions a
  /// linearly implicit scheme over a wall that has no assembled tangent (a shell).
  std::unique_ptr<wall::WallModel> preconditioner_wall;
  /// A membrane wall's law checked for strong ellipticity at every accepted state.
  std::unique_ptr<LawStabilityWatch> law_watch;

  bool root() const { return rank == 0; }
  std::size_t num_nodes() const { return m.num_nodes(); }
  bool adaptive() const { return integrator->adaptive(); }
};

/// The time step. Euler and Heun without time.dt: half the measured Eq. 19 bound
/// (measured for the Hooke membrane), scaled down by rho_Hooke / rho_wall of the
/// velocity Jacobian at t = 0 where this wall is stiffer (stiff laws such as Skalak with
/// a large C, thick shells); both radii are estimated on separate probe walls so that the
/// run itself is unchanged. RKC: the error control chooses dt, the spectral radius the
/// stages. Throws io::SceneError if the fixed steps to t_end exceed time.max_steps.
TimeStepChoice choose_time_step(const RunSetup& s);

} // namespace capsule::driver
