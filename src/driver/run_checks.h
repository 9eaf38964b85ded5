// The checks of a run: after every step (run-away, steady state) and at its end (the
// warnings of issue 11 and 20: not steady, compressive tensions, mesh-scale buckling,
// volume drift, a saddle of the shell's director energy). Each end-of-run check writes
// its summary keys into the summary and its warning, if any, into the list.
#pragma once

#include "analysis/motion.h"

#include "driver/capsule_velocity.h"
#include "driver/run_state.h"
#include "flow/background_flow.h"
#include "geometry/inertia_ellipsoid.h"
#include "io/scene.h"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace capsule::driver
{

/// Why a proposed step is refused ("" if it is not), and whether that is a slow volume
/// drift rather than an instability.
struct StepVerdict
{
  std::string failure;
  bool drift = false;       ///< a smooth volume drift (the discretization's), not a blow-up
  double last_dv_step = 0;  ///< the volume change of the refused step, over the initial volume
};

/// Run-away tests of the proposed state @p sn after the step from @p shape (@p shape0 at
/// t = 0): non-finite, nodes far faster than the flow (@p v's largest speeds; a start
/// away from the stress-free shape and a bending energy relax faster, @p dx the Table I
/// mesh size), volume change above stop.max_volume_change, area ratio beyond
/// stop.max_area_ratio.
StepVerdict check_step(const geometry::ShapeMeasures& sn, const geometry::ShapeMeasures& shape,
                       const geometry::ShapeMeasures& shape0, const CapsuleVelocity& v,
                       const flow::BackgroundFlow& flow, double ell, double dx,
                       const io::Scene& sc);

/// The fewest accepted states in the last stop.steady_window for the steady stop to judge it.
inline constexpr std::size_t min_steady_samples = 5;

/// Record the accepted state (t, D12, Theta) in @p recent (the last max(1,
/// stop.steady_window, stop.periodic_window if a periodic stop is asked) of flow time
/// kept) and say whether the run is steady: with stop.steady_tolerance, D12 and Theta
/// ranged over less than it (times D12 and pi) in the last stop.steady_window, which
/// holds at least min_steady_samples states.
bool record_and_test_steady(std::deque<std::array<double, 3>>& recent, double t,
                            const geometry::ShapeMeasures& shape, const io::Scene& sc);

/// Theta's (and D12's) oscillation over the last stop.periodic_window of @p recent and
/// whether it is periodic: at least two whole cycles whose periods and amplitudes agree
/// within stop.periodic_tolerance (analysis/motion.h's oscillation of the unwrapped
/// Theta). A capsule whose axis turned by more than 1.5 pi in the window tumbles: then
/// theta holds the period of its half turns (the shape repeats; Jeffery's period is
/// twice it), periodic when two or more took the same time within the tolerance.
struct PeriodicState
{
  bool periodic = false;
  bool tumbling = false;
  analysis::Periodicity theta, d12;
};

/// The periodic test of @p recent at time @p t (never periodic without
/// stop.periodic_tolerance, or before one stop.periodic_window has passed).
PeriodicState test_periodic(const std::deque<std::array<double, 3>>& recent, double t,
                            const io::Scene& sc);

/// What the end-of-run checks need.
struct RunEnd
{
  const RunSetup& setup;
  const RunState& state;
  const geometry::ShapeMeasures& shape;  ///< at the final time
  const geometry::ShapeMeasures& shape0; ///< at t = 0
  bool failed;         ///< the run stopped unstable or drifting
  bool output_failed;  ///< a write failed
  bool stopped_steady; ///< the steady (or the periodic) stop ended it
  bool unsettled;      ///< until steady, but time.t_max was reached unsettled
};

/// Steadiness: D12_change_last_unit_time and the "not steady" warning; for a run until
/// steady, the ranges over the last window and the warning naming time.t_max.
void check_steadiness(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings);

/// Compressive tensions (a membrane buckles there, Lac et al. 2004; a shell's wrinkles
/// not resolved by the mesh, Eq. 28): compressed_area_fraction, min_tension_over_Gs.
/// Collective (the wall's tensions).
void check_compression(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings);

/// A membrane wall whose stretches entered the range where its law is not strongly
/// elliptic (issue 40): law_not_elliptic_first_t, law_not_elliptic_area_fraction and the
/// warning; nothing when it never did.
void check_law_stability(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings);

/// Mesh-scale buckling of a membrane: mesh_roughness, mesh_roughness_t0.
void check_mesh_roughness(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings);

/// The plane wall's smallest gap over the run (boundary_min_gap, in ell) and a warning
/// when it fell below the mesh size: the gap's traction is then resolved by less than an
/// element (docs/plane_wall.md: a rigid sphere's drag 6 % low at gap/edge 0.85).
void check_wall_gap(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings);

/// The two capsules' smallest node distance over the run (pair_min_gap, in ell) and a
/// warning when it fell below the mesh size (capsule.pair).
void check_pair_gap(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings);

/// Volume drift above 1 % (a Stokes capsule keeps its volume).
void check_volume(const RunEnd& r, std::vector<std::string>& warnings);

/// A saddle of the shell's director equilibrium: first_saddle_t and the warning; returns
/// the warning ("" if none), which also explains a failed run.
std::string check_saddle(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings);

} // namespace capsule::driver
