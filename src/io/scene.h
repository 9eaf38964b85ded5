// Scene files (TOML) for `capsule run`: every key, its default and its valid range.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace capsule::io
{

/// Bad scene input: the message names the file and the key.
class SceneError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// A scene file as parsed (the TOML table), defined in scene.cpp.
struct SceneSource;

/// A capsule in a linear Stokes flow (simple shear v = (gamma_dot y, 0, 0), Eq. 1, by
/// default). Units: the capsule radius ell, the flow's reference rate (gamma_dot for
/// the shear) and the viscosity mu are 1, so times are in 1/rate and G_s = 1/Ca_s. The
/// scene holds what the user wrote; wall::wall_parameters derives Ca_s and G_s.
struct Scene
{
  std::string file;     ///< scene path ("" for built-in defaults)
  std::string base_dir; ///< directory relative mesh paths are resolved from

  // [capsule]
  std::string mesh = "icosphere:1280"; ///< capsule.mesh
  /// capsule.orientation: where the mesh's x axis is turned (a spheroid's symmetry axis)
  std::array<double, 3> orientation{1, 0, 0};
  /// capsule.position: where the capsule's reference centre is put at t = 0 (in ell)
  std::array<double, 3> position{0, 0, 0};
  /// capsule.pair: a second, identical capsule, the two centred at position -/+ pair/2
  /// (in ell); unset: one capsule
  std::optional<std::array<double, 3>> pair;
  double radius = 1.0;                 ///< capsule.radius (sphere meshes; length unit)
  /// capsule.initial_shape: the shape at t = 0 apart from the stress-free mesh ("" = it)
  std::string initial_shape;
  /// capsule.initial_size: "volume" or "area", what a mapped initial shape keeps
  std::string initial_size = "volume";
  double inflation = 1; ///< capsule.inflation: the initial shape scaled by it (prestress)
  std::string wall = "membrane";       ///< capsule.wall: membrane | shell | auto
  std::optional<double> thickness;     ///< capsule.thickness alpha (wall thickness / ell)
  std::string shell_tying = "mitc3";   ///< capsule.shell_tying: mitc3 | duran_liberman
  /// capsule.shell_newton_rtol: the shell's Newton stops at |r| <= rtol |r_0| (it changes
  /// the numbers, so it is a scene key and part of a checkpoint's identity).
  double shell_newton_rtol = 1e-5;
  /// capsule.shell_layout: replicated (every rank solves the whole wall) | distributed
  /// (the wall partitioned over the MPI ranks; mitc3 only).
  std::string shell_layout = "replicated";
  std::string element = "p1";          ///< capsule.element: p1 (flat) | p2 (curved six-node)
  std::string law = "hooke";           ///< capsule.law (a file of forms/laws/; membrane)
  /// capsule.law naming a law file (io::names_law_file): its absolute path, resolved
  /// from the scene's folder (io::resolve_law_file); "" for a built-in law.
  std::string law_path;
  std::map<std::string, double> law_parameters; ///< capsule.law_parameters.*
  /// capsule.bending_modulus E_b = kappa / (G_s ell^2): a Helfrich bending energy added
  /// to the membrane law (unset: none)
  std::optional<double> bending_modulus;
  double spontaneous_curvature = 0; ///< capsule.spontaneous_curvature c0 ell (with bending)

  // [flow]
  std::string flow_type = "shear"; ///< flow.type: shear | planar_extension | linear | rest
  std::array<double, 9> gradient{}; ///< flow.gradient (row major; flow.type = "linear")
  double Ca_s = 0.6; ///< flow.Ca_s = mu rate ell / G_s (Eq. 17); unused if Ca_v is given
  /// flow.Ca_v = mu rate / G (Eq. 16), given instead of Ca_s: Ca_s = Ca_v / alpha.
  std::optional<double> Ca_v;
  /// flow.viscosity_ratio lambda: inner over outer viscosity (1: Eq. 14 as it stands;
  /// otherwise the double-layer equation, driver/contrast_solve.h).
  double viscosity_ratio = 1;

  // [boundary]
  /// boundary.type: "none" (unbounded fluid) or "plane" (a no-slip plane y = 0, Blake's
  /// image system, fluid/plane_wall.h)
  std::string boundary = "none";

  // [contact]
  /// contact.range: the repulsion's range d0 in ell (between the capsules of capsule.pair
  /// and between a capsule and the plane wall); unset: no repulsion
  std::optional<double> contact_range;
  double contact_strength = 1; ///< contact.strength: its traction at zero gap, in G_s/ell

  // [time]
  double t_end = 4.0;          ///< time.t_end in 1/gamma_dot
  double max_steps = 1e7;      ///< time.max_steps: refuse runs of more steps
  std::optional<double> dt;    ///< time.dt; unset: Eq. 19 (see default_time_step)
  std::string scheme = "euler"; ///< time.scheme: euler (Eq. 15) | heun | rkc | ros2
  double tolerance = 1e-4;      ///< time.tolerance: rkc, ros2 position error per unit time
  std::string preconditioner = "local"; ///< time.preconditioner: ros2's Krylov solves
  std::string jacobian_fluid = "operator"; ///< time.jacobian_fluid: J's single layer
  double jacobian_refresh = 0.02; ///< time.jacobian_refresh: edge change before a rebuild
  int spectral_refresh = 25;    ///< time.spectral_refresh: rkc steps between rho estimates
  int max_stages = 200;         ///< time.max_stages: rkc
  int stages = 0;               ///< time.stages: rkc fixed stage count (needs time.dt)

  // [fluid]
  double near_factor = 2.0; ///< fluid.near_factor (see StokesletOptions)
  int singular_points = 8;  ///< fluid.singular_points
  std::string far_rule = "dunavant3"; ///< fluid.far_rule (see fluid::FarRule)
  double correction_factor = 2.0;     ///< fluid.correction_factor
  /// fluid.correction_blend (0: hard switch; unset: driver::default_correction_blend)
  std::optional<double> correction_blend;
  bool keep_volume = false;           ///< fluid.keep_volume: remove the discrete volume flux
  std::string far_field = "auto";     ///< fluid.far_field: auto | direct | treecode
  std::optional<int> treecode_degree; ///< fluid.treecode_degree (unset: from the mesh)
  double treecode_theta = 0.6;        ///< fluid.treecode_theta

  // [output]
  std::string out_dir = "out";      ///< output.dir
  bool fields = true;               ///< output.fields: write fields.xdmf
  std::optional<double> fields_interval; ///< output.fields_interval (default t_end/40)
  /// output.checkpoint_interval: a checkpoint every this much flow time (unset: none
  /// by flow time).
  std::optional<double> checkpoint_interval;
  double checkpoint_minutes = 10; ///< output.checkpoint_minutes: and every this many
                                  ///< minutes of wall-clock time (0: none by the clock)

  // [stop] run-away detection
  double max_volume_change = 0.05; ///< stop.max_volume_change (relative)
  double max_area_ratio = 4.0;     ///< stop.max_area_ratio (area / initial area)
  /// stop.steady_tolerance: stop before t_end once D12 has settled: over the last
  /// stop.steady_window of flow time its range is below this times D12 and the range of
  /// Theta below this times pi (unset: run to t_end).
  std::optional<double> steady_tolerance;
  double steady_window = 2.0; ///< stop.steady_window
  /// stop.periodic_tolerance: a run until steady also stops once Theta oscillates
  /// periodically: over the last stop.periodic_window, at least two whole cycles whose
  /// periods and amplitudes agree within this (relative); unset: no periodic stop.
  std::optional<double> periodic_tolerance;
  double periodic_window = 20.0; ///< stop.periodic_window

  // [goal] what the run is for (issue 11): used by capsule.wall = "auto" and the stop.
  std::string goal_quantity = "D12"; ///< goal.quantity: D12 | theta_over_pi | L1 | L2 | L3
                                     ///< | wrinkle_wavelength
  double goal_tolerance = 1e-2;      ///< goal.tolerance: relative error wanted
  bool goal_given = false;           ///< a [goal] table is present
  /// goal.plan: capsule run chooses the mesh, element and time settings by capsule plan
  /// (pilot runs, driver/plan.h) before it runs; false: the goal only drives
  /// capsule.wall = "auto" and the steady stop.
  bool goal_plan = true;
  /// Set by the planner on the run it chose (not a scene key): recorded in the run's
  /// checkpoints, so that `capsule resume` finishes it as a planned run.
  bool planned = false;
  /// goal.safety: the plan picks the cheapest candidate predicted within safety x
  /// goal.tolerance (docs/plan.md: 1 met the tolerance in 12 of 12 validation cases).
  double goal_safety = 1.0;
  bool until_steady = false;         ///< goal.at = "steady" or time.t_end = "steady"
  double t_max = 30;                 ///< time.t_max: bound of a run until steady

  std::set<std::string> given; ///< keys present in the file or --set
  /// The --set strings, as given (with_values appends its values): what a checkpoint
  /// records, so that `capsule resume` reads the same scene.
  std::vector<std::string> overrides;
  /// The parsed file with the overrides applied (immutable, shared by copies): what
  /// with_values starts from, so that the file is read from disk once.
  std::shared_ptr<const SceneSource> source;
};

/// A value of a scene key given in code (with_values): a string, a number or a boolean.
using SceneValue = std::variant<std::string, double, bool>;

/// Read @p path (may be "" for defaults) and apply @p overrides of the form
/// "section.key=value" (value in TOML syntax; bare words are taken as strings).
/// Unknown keys, wrong types and out-of-range values throw SceneError naming the key.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

/// The scene @p scene with @p values set (key -> value, as if given by --set), read again
/// in memory from the scene's source: the defaults that depend on other keys (the P2
/// quadrature) follow, and every check runs. The planner builds its pilot and chosen
/// scenes with it.
Scene with_values(const Scene& scene,
                  const std::vector<std::pair<std::string, SceneValue>>& values);

/// Every setting that changes a run's numbers, as key -> exact value text (doubles in
/// shortest round-trip form): what a checkpoint must agree on. Leaves out output.dir
/// and the checkpoint keys.
std::map<std::string, std::string> scene_settings(const Scene& scene);

/// Text listing every scene key with its meaning, range and default, for --help
/// (generated from scene_keys()).
std::string scene_keys_help();

/// The scene keys as a Markdown table (key, type, values, default, meaning), the same
/// entries as scene_keys_help: docs/scene_keys.md is `capsule keys`.
std::string scene_keys_markdown();

} // namespace capsule::io
