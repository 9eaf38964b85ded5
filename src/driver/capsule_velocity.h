// The right-hand side of Eq. 15: node velocities from the wall load (Eq. 22-24a), the
// Stokeslet integral (Eq. 14) and the undisturbed flow, with a viscosity contrast the
// double-layer equation solved for them (contrast_solve.h), and the volume flux removed
// where the inner liquid must keep its volume.
#pragma once

#include "driver/contact_load.h"
#include "driver/contrast_solve.h"
#include "flow/background_flow.h"
#include "fluid/plane_wall.h"
#include "fluid/stokeslet.h"
#include "mesh/surface_mesh.h"
#include "wall/wall_model.h"

#include <cmath>
#include <span>
#include <vector>

namespace capsule::driver
{

/// Node velocities of Eq. 15 for node positions (3 per node). Keeps the load of the last
/// evaluation and what run-away detection needs; throws time::EvaluationFailure when the
/// wall solve fails or a value is not finite. Under MPI each rank sums its block of
/// Stokeslet targets (fopt.target_begin/end) and the blocks are added up.
struct CapsuleVelocity
{
  const mesh::SurfaceMesh& m;
  wall::WallModel& wall;
  const flow::BackgroundFlow& flow;
  const fluid::StokesletOptions& fopt;
  int nranks = 1;
  double mu = 1;
  /// The viscosity-contrast solve (flow.viscosity_ratio != 1), or none: at lambda = 1 the
  /// velocity is Eq. 14 as it stands.
  ContrastSolver* contrast = nullptr;
  /// Remove the discrete volume flux of each velocity (geometry::remove_volume_flux):
  /// set by fluid.keep_volume, and for a capsule started away from its stress-free shape
  /// (prestressed), whose large
  /// uniform normal load the discrete single layer would leak (volume -1.9 % by t = 6 at
  /// capsule.inflation = 1.1, Ca_s = 0.1, icosphere:1280). Off by default: a run started
  /// stress-free keeps Eq. 14 as it stands, bit for bit.
  bool keep_volume = false;
  /// The triangles of each closed surface of m (capsule.pair: two), whose volume fluxes
  /// keep_volume removes one by one; empty: m is one surface.
  std::vector<std::span<const std::int32_t>> surfaces;
  /// The short-range repulsion of contact.range (none: off), added to the wall's load.
  const ContactLoad* contact_load = nullptr;
  /// The most node pairs within the repulsion's range at any evaluation.
  std::size_t contact_pairs_max = 0;
  /// With contact_load: the wall's own load of the last evaluation (q without the
  /// repulsion), the base of the linearization's finite differences of the wall.
  std::vector<double> q_wall;
  /// The wall's load at @p pos into q (and q_wall), plus the repulsion; throws
  /// time::EvaluationFailure when the wall solve fails.
  void load(std::span<const double> pos);
  /// The wall's own load of the last evaluation (q_wall with contact, else q).
  const std::vector<double>& wall_load() const { return contact_load ? q_wall : q; }
  /// remove_volume_flux of @p vel at @p pos over each surface.
  void remove_volume_fluxes(std::span<const double> pos, std::span<double> vel) const;
  /// The no-slip plane of boundary.type = "plane", whose image (Blake 1971) is added to
  /// the single layer at this rank's targets; none in unbounded fluid.
  const fluid::PlaneWall* plane_wall = nullptr;
  fluid::PlaneWallOptions plane_wall_options{};
  std::vector<double> q;          ///< load of the last evaluation
  std::vector<double> x_last;     ///< positions of the last evaluation
  double length_scale = 1;        ///< ell (finite-difference steps of the linearization)
  double vmax = 0, umax = 0;      ///< largest node / undisturbed speed since reset()
  /// vmax and umax of the last evaluation only, not the largest since reset(): a linearly
  /// implicit scheme evaluates at stage states of rejected attempts (far off the solution
  /// where a growing mode made I - h gamma J nearly singular) and ends each step with
  /// f(x_new), the state the run checks judge.
  bool last_evaluation_only = false;
  double t_wall = 0, t_fluid = 0; ///< seconds in the wall and in the fluid
  long evaluations = 0;

  /// Forget the largest speeds (at the start of a step).
  void reset() { vmax = umax = 0; }

  /// The positions of the last evaluation (the wall's last load()).
  const std::vector<double>& last_positions() const { return x_last; }

  /// @p vel (3 per node) at positions @p pos.
  void operator()(std::span<const double> pos, std::span<double> vel);
};

} // namespace capsule::driver
