#include "driver/run_checks.h"

#include "geometry/inertia_ellipsoid.h"
#include "geometry/mesh_roughness.h"
#include "mesh/initial_shape.h"
#include "numerics/vec3.h"
#include "wall/wall_factory.h"
#include "wall/wall_kinds.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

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
} // namespace

StepVerdict check_step(const geometry::ShapeMeasures& sn, const geometry::ShapeMeasures& shape,
                       const geometry::ShapeMeasures& shape0, const CapsuleVelocity& velocity,
                       const flow::BackgroundFlow& flow, double ell, double dx,
                       const io::Scene& sc)
{
  StepVerdict v;
  const double dv = sn.volume / shape0.volume - 1, ar = sn.area / shape0.area;
  // The speed nodes may reach: the flow's, and for a capsule started away from its
  // stress-free shape the elastic relaxation's, of order G_s ell / mu = ell / Ca_s here,
  // up to 1/lambda times more with a less viscous inner liquid (the contrast operator's
  // inverse is bounded by (1 + lambda)/(2 lambda), times the 2/(1 + lambda) of the
  // right-hand side; a red cell on a spheroidal stress-free shape at lambda = 0.2 reached
  // 276 ell*rate at t = 0 with ell/Ca_s = 10 on spheroid:0.6824:320). The drift test
  // below keeps the bound without the 1/lambda, as before.
  double speed = std::max(velocity.umax, flow.rate() * ell), speed_drift = speed;
  if (sc.inflation != 1 || !mesh::is_reference_shape(sc.initial_shape))
  {
    const double elastic = ell / wall::wall_parameters(sc).Ca_s;
    speed_drift = std::max(speed, elastic);
    speed = std::max(speed, elastic / std::min(1.0, sc.viscosity_ratio));
  }
  // A Helfrich bending energy relaxes the mesh-scale curvature of the discrete start (no
  // polyhedron is its discrete equilibrium) at speeds of order kappa / (mu ell dx) =
  // (E_b / Ca_s) (ell / dx) ell*rate: measured at t = 0 (E_b = 100, Ca_s = 0.6,
  // icosphere:80 to 5120), 0.23-0.28 times it, growing as 1/dx (issue 36: E_b >= 20 on
  // icosphere:320 was stopped at step 1 as a run-away, at any time step).
  if (sc.bending_modulus && *sc.bending_modulus > 0)
  {
    const double bending = *sc.bending_modulus / wall::wall_parameters(sc).Ca_s * ell * ell / dx;
    speed_drift = std::max(speed_drift, bending);
    speed = std::max(speed, bending / std::min(1.0, sc.viscosity_ratio));
  }
  if (!std::isfinite(sn.volume) || !std::isfinite(sn.area))
    v.failure = "the velocity or positions are no longer finite";
  else if (velocity.vmax > 20 * speed)
    v.failure = fmt::format("a node moves at {:.3g} ell*rate, far above the flow speed",
                            velocity.vmax);
  else if (std::abs(dv) > sc.max_volume_change)
  {
    v.failure = fmt::format("the volume changed by {:.2f}% (stop.max_volume_change = {})",
                            100 * dv, sc.max_volume_change);
    // A slow, smooth drift (the last step made under 1 % of the change, nodes at the
    // flow's speed) is the discretization's volume error, not an instability.
    v.last_dv_step = std::abs(sn.volume - shape.volume) / shape0.volume;
    v.drift = v.last_dv_step < 0.01 * std::abs(dv) && velocity.vmax < 3 * speed_drift;
  }
  else if (ar > sc.max_area_ratio || ar < 1.0 / sc.max_area_ratio)
    v.failure = fmt::format("the area ratio reached {:.3f} (stop.max_area_ratio = {})", ar,
                            sc.max_area_ratio);
  return v;
}

bool record_and_test_steady(std::deque<std::array<double, 3>>& recent, double t,
                            const geometry::ShapeMeasures& shape, const io::Scene& sc)
{
  const double recent_span = std::max({1.0, sc.steady_window,
                                       sc.periodic_tolerance ? sc.periodic_window : 0.0});
  recent.push_back({t, shape.D12, shape.theta});
  while (recent.size() > 2 && recent[1][0] <= t - recent_span)
    recent.pop_front();
  if (sc.steady_tolerance && t >= sc.steady_window && recent.front()[0] <= t - sc.steady_window)
  {
    double dlo = INFINITY, dhi = -INFINITY, tlo = INFINITY, thi = -INFINITY;
    std::size_t samples = 0;
    for (const auto& r : recent)
      if (r[0] >= t - sc.steady_window - 1e-12)
        dlo = std::min(dlo, r[1]), dhi = std::max(dhi, r[1]), tlo = std::min(tlo, r[2]),
        thi = std::max(thi, r[2]), ++samples;
    // A range over a few samples proves nothing (issue 36: large RKC steps stopped a run
    // "steady" at t = 0.3): judge only a window that holds enough steps.
    if (samples < min_steady_samples)
      return false;
    return dhi - dlo <= *sc.steady_tolerance * std::abs(shape.D12)
           && thi - tlo <= *sc.steady_tolerance * M_PI;
  }
  return false;
}

PeriodicState test_periodic(const std::deque<std::array<double, 3>>& recent, double t,
                            const io::Scene& sc)
{
  PeriodicState p;
  if (!sc.periodic_tolerance || recent.empty() || recent.front()[0] > t - sc.periodic_window)
    return p;
  std::vector<double> ts, d12, theta;
  for (const auto& r : recent)
    ts.push_back(r[0]), d12.push_back(r[1]), theta.push_back(r[2]);
  const double from = t - sc.periodic_window, tol = *sc.periodic_tolerance;
  // Theta within the steady tolerance (or 1e-3 pi) is steady, not oscillating
  const double still = sc.steady_tolerance.value_or(1e-3);
  p.d12 = analysis::oscillation(ts, d12, from, still * std::abs(d12.back()));
  theta = analysis::unwrap(theta, M_PI); // the long axis: a turn by pi is the same axis
  const std::size_t i0 = std::size_t(std::lower_bound(ts.begin(), ts.end(), from) - ts.begin());
  if (std::abs(theta.back() - theta[std::min(i0, theta.size() - 1)]) > 1.5 * M_PI)
  {
    // Tumbling: the axis turns on; its half turns (the shape repeats) must take equal times.
    p.tumbling = true;
    std::vector<double> twice(theta.size());
    for (std::size_t i = 0; i < theta.size(); ++i)
      twice[i] = 2 * theta[i];
    p.theta = analysis::phase_period(ts, twice, from);
    p.periodic = p.theta.cycles >= 2 && p.theta.period_spread <= tol * p.theta.period;
    return p;
  }
  p.theta = analysis::oscillation(ts, theta, from, still * M_PI);
  p.periodic = p.theta.cycles >= 2 && p.theta.period_spread <= tol * p.theta.period
               && std::abs(p.theta.amplitude_ratio - 1) <= tol;
  return p;
}

void check_steadiness(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings)
{
  const io::Scene& sc = r.setup.sc;
  const double t = r.state.t;
  const geometry::ShapeMeasures& shape = r.shape;
  if (!r.failed && r.state.recent.size() > 1 && r.state.recent.front()[0] <= t - 1 + 1e-9)
  {
    // The change of D12 over the last unit of flow time (from the last entry at or
    // before t - 1).
    double d_ago = r.state.recent.front()[1];
    for (const auto& e : r.state.recent)
      if (e[0] <= t - 1 + 1e-9)
        d_ago = e[1];
    const double dD = shape.D12 - d_ago;
    j["D12_change_last_unit_time"] = dD;
    // A capsule at rest that stays round (D12 ~ 0) has nothing to settle: 1e-6 is below
    // any D12 a mesh resolves.
    if (!r.stopped_steady && !r.unsettled && std::abs(dD) > 1e-3 * std::abs(shape.D12)
        && !(sc.flow_type == "rest" && std::abs(dD) <= 1e-6))
      warnings.push_back(fmt::format(
          "not steady: D12 changed by {:+.2g} ({:+.2g} %) over the last unit of flow time; "
          "run longer (time.t_end) or set stop.steady_tolerance", dD, 100 * dD / shape.D12));
  }
  if (sc.until_steady && sc.steady_tolerance && !r.failed)
  {
    // The ranges of D12 (relative) and Theta (over pi) in the last stop.steady_window:
    // what the steady stop compares with stop.steady_tolerance.
    double dlo = INFINITY, dhi = -INFINITY, tlo = INFINITY, thi = -INFINITY;
    for (const auto& e : r.state.recent)
      if (e[0] >= t - sc.steady_window - 1e-12)
        dlo = std::min(dlo, e[1]), dhi = std::max(dhi, e[1]), tlo = std::min(tlo, e[2]),
        thi = std::max(thi, e[2]);
    const bool window_covered = !r.state.recent.empty() && r.state.recent.front()[0] <= t - sc.steady_window + 1e-12;
    const double dr = (dhi - dlo) / std::abs(shape.D12), tr = (thi - tlo) / M_PI;
    if (window_covered)
    {
      j["steady_window_D12_range"] = dr;
      j["steady_window_theta_range_over_pi"] = tr;
    }
    if (r.unsettled)
      warnings.push_back(fmt::format(
          "not steady: time.t_max = {:g} was reached before D12 and Theta settled to "
          "stop.steady_tolerance = {:g} over stop.steady_window = {:g}{}; the values are not "
          "the steady ones: raise time.t_max{}",
          sc.t_end, *sc.steady_tolerance, sc.steady_window,
          window_covered ? fmt::format(" (over the last window D12 ranged over {:.2g} of "
                                       "itself, Theta over {:.2g} pi)", dr, tr)
                         : std::string(),
          sc.periodic_tolerance
              ? fmt::format(", and Theta was not periodic either (stop.periodic_tolerance = "
                            "{:g}: {} whole cycles in the last {:g}; capsule motion DIR shows "
                            "the motion)", *sc.periodic_tolerance,
                            test_periodic(r.state.recent, t, sc).theta.cycles,
                            sc.periodic_window)
              : std::string(", or set stop.periodic_tolerance if the capsule oscillates")));
  }
}

void check_compression(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings)
{
  const io::Scene& sc = r.setup.sc;
  const mesh::SurfaceMesh& m = r.setup.m;
  const std::vector<double>& x = r.state.x;
  const double dx = r.setup.dx, ell = r.setup.ell;
  if (!r.failed && !r.output_failed)
  {
    // Compressive tensions: a membrane has no bending stiffness and buckles at the mesh
    // scale where the smaller principal tension is negative (Lac et al. 2004).
    std::vector<double> tens;
    try
    {
      tens = r.setup.wall->principal_tensions(); // collective, at the last load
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
        const double A = 0.5 * numerics::norm(numerics::triangle_normal(x, tr[0], tr[1], tr[2]));
        area += A;
        const double t2 = tens[2 * e + 1] / r.setup.wp.G_s;
        tmin = std::min(tmin, t2);
        if (t2 < -1e-3)
          comp += A;
      }
      j["compressed_area_fraction"] = comp / area;
      j["min_tension_over_Gs"] = tmin;
      const wall::WallKind& kind = wall::wall_kind(sc.wall);
      if (comp > 0.01 * area && kind.membrane_law && sc.bending_modulus)
      {
        // A membrane with Helfrich bending wrinkles like a shell of the same K_b:
        // E_b = alpha^2/3, so Eq. 28's lambda_e ~ 2.5 sqrt(alpha) ell with alpha = sqrt(3 E_b).
        const double alpha_eq = std::sqrt(3 * *sc.bending_modulus);
        const double lam = 2.5 * std::sqrt(alpha_eq) * ell;
        if (lam < 4 * dx)
          warnings.push_back(fmt::format(
              "compressive tensions on {:.0f} % of the wall: wrinkles of lambda_e ~ {:.3g} "
              "ell (Eq. 28 with the bending modulus's equivalent alpha = sqrt(3 E_b) = {:.3g}) "
              "are expected, under 4 dx = {:.3g} ell of this mesh: they are not resolved; "
              "refine the mesh for wrinkle results",
              100 * comp / area, lam / ell, alpha_eq, 4 * dx / ell));
      }
      else if (comp > 0.01 * area && kind.membrane_law)
        warnings.push_back(fmt::format(
            "compressive tensions on {:.0f} % of the wall (smallest principal tension {:.2g} "
            "G_s): a membrane has no bending stiffness and buckles there at the mesh scale "
            "(Lac et al. 2004), which changes D12 and Theta; use capsule.wall = \"shell\" "
            "with the wall's thickness (its wrinkles have lambda_e ~ 2.5 sqrt(alpha) ell, "
            "Eq. 28)",
            100 * comp / area, tmin));
      if (comp > 0.01 * area && kind.thickness && sc.thickness)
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
}

void check_mesh_roughness(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings)
{
  const io::Scene& sc = r.setup.sc;
  const mesh::SurfaceMesh& m = r.setup.m;
  const std::vector<double>& x = r.state.x;
  const double dx = r.setup.dx, ell = r.setup.ell;
  const geometry::ShapeMeasures& shape = r.shape;
  {
    // Mesh-scale buckling: the second difference of the normal umbrella offsets grows
    // from the reference mesh's own level (valence defects, flat facets) when a
    // compressed membrane buckles at the mesh scale (geometry/mesh_roughness.h).
    const int npt = static_cast<int>(m.nodes_per_triangle());
    // A capsule started away from its stress-free shape: the baseline is the initial
    // shape's roughness about its own ellipsoid, measured as at the end (a biconcave cell
    // is far from its ellipsoid without any buckling).
    // The same holds for a stress-free shape far from an ellipsoid (capsule.mesh =
    // "red_cell:N_E"): the baseline is the larger of the two.
    const bool reshaped = sc.inflation != 1 || !mesh::is_reference_shape(sc.initial_shape);
    double r0 = reshaped ? 0.0 : geometry::mesh_roughness(m.x, m.triangles, npt);
    {
      const geometry::ShapeMeasures& s0 = r.shape0;
      const double ax0[3] = {s0.L1, s0.L2, s0.L3};
      const auto xs0 = geometry::project_on_ellipsoid(r.setup.x0, s0.centroid.data(), ax0,
                                                      s0.theta);
      r0 = std::max(r0, geometry::mesh_roughness_excess(r.setup.x0, xs0, m.triangles, npt));
    }
    const double ax[3] = {shape.L1, shape.L2, shape.L3};
    const auto xs = geometry::project_on_ellipsoid(x, shape.centroid.data(), ax, shape.theta);
    const double r1 = geometry::mesh_roughness_excess(x, xs, m.triangles, npt);
    j["mesh_roughness"] = r1;
    j["mesh_roughness_t0"] = r0;
    const double r_ref = std::max(r0, kBucklingRoughnessFloor);
    if (!r.failed && wall::wall_kind(sc.wall).membrane_law && r1 > kBucklingRoughness * r_ref)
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
}

void check_law_stability(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings)
{
  const LawStabilityRecord& rec = r.state.law_stability;
  if (rec.first_t < 0)
    return;
  const std::string law = r.setup.sc.law;
  j["law_not_elliptic_first_t"] = rec.first_t;
  j["law_not_elliptic_area_fraction"] = rec.area_fraction;
  warnings.push_back(fmt::format(
      "the wall's stretches entered the range where law '{}' is not strongly elliptic, first "
      "at t = {:.4g} (principal stretches {:.3g}, {:.3g}), on up to {:.2g} % of its area: the "
      "law is materially unstable there (a state can localize or snap at any mesh size), so "
      "results there depend on the mesh; 'capsule law {}' shows the range",
      law, rec.first_t, rec.lambda1, rec.lambda2, 100 * rec.area_fraction, law));
}

void check_wall_gap(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings)
{
  const double gap = r.state.min_wall_gap, dx = r.setup.dx, ell = r.setup.ell;
  if (gap < 0)
    return;
  j["boundary_min_gap"] = gap / ell;
  if (gap < dx)
    warnings.push_back(fmt::format(
        "the capsule came within {:.3g} ell of the wall (at its closest), less than the mesh "
        "size dx = {:.3g} ell: the load in the gap is resolved by less than an element, and "
        "the motion there is under-resolved (a rigid sphere's drag is 6 % low at gap/dx "
        "0.85 on icosphere:1280, docs/plane_wall.md); {}",
        gap / ell, dx / ell,
        r.setup.sc.contact_range
            ? fmt::format("contact.range = {:g} held it at that distance", *r.setup.sc.contact_range)
            : std::string("use a finer mesh or start higher, or set contact.range (about dx) "
                          "for a repulsion from the wall")));
}

void check_pair_gap(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings)
{
  const double gap = r.state.min_pair_gap, dx = r.setup.dx, ell = r.setup.ell;
  if (gap < 0)
    return;
  j["pair_min_gap"] = gap / ell;
  if (gap < dx)
    warnings.push_back(fmt::format(
        "the two capsules came within {:.3g} ell of each other (node to node, at the closest), "
        "less than the mesh size dx = {:.3g} ell: the fluid squeezed between them is resolved "
        "by less than an element (two rigid spheres approaching: drag 4 % low at a gap of "
        "half an edge on icosphere:1280, docs/two_surfaces.md); {}",
        gap / ell, dx / ell,
        r.setup.sc.contact_range
            ? fmt::format("contact.range = {:g} held them at that distance", *r.setup.sc.contact_range)
            : std::string("use a finer mesh or a larger offset, or set contact.range (about dx) "
                          "for a repulsion that keeps them apart")));
}

void check_volume(const RunEnd& r, std::vector<std::string>& warnings)
{
  const geometry::ShapeMeasures& shape = r.shape;
  {
    // Volume drift: a Stokes capsule keeps its volume; the discretization does not
    // exactly (flat triangles, first-order time steps). Above 1 % the shape (D12 of an
    // inflated or deflated capsule) is no longer the one of the scene's capsule.
    const double dv = shape.volume / r.shape0.volume - 1;
    if (!r.failed && std::abs(dv) > 0.01)
      warnings.push_back(fmt::format(
          "the volume changed by {:+.2f} % (a Stokes capsule keeps it): D12 and Theta are "
          "those of a {} capsule; refine the mesh (or capsule.element = \"p2\"), reduce "
          "the time error, or stop earlier",
          100 * dv, dv > 0 ? "swollen" : "shrunken"));
    if (r.setup.capsules() > 1)
    {
      // The second capsule of capsule.pair (the run's checks judge the first).
      const double dv2 = geometry::inertia_ellipsoid(r.state.x, r.setup.capsule_triangles(1),
                                                     r.setup.m.order).volume / r.shape0.volume - 1;
      if (!r.failed && std::abs(dv2) > 0.01)
        warnings.push_back(fmt::format(
            "the second capsule's volume changed by {:+.2f} % (a Stokes capsule keeps it): "
            "refine the mesh, reduce the time error, or stop earlier", 100 * dv2));
    }
  }
}

std::string check_saddle(const RunEnd& r, nlohmann::json& j, std::vector<std::string>& warnings)
{
  const io::Scene& sc = r.setup.sc;
  const double t = r.state.t, dx = r.setup.dx, ell = r.setup.ell;
  std::string saddle_message;
  if (r.state.first_saddle_t >= 0)
  {
    // The director field solved for at fixed mid-surface was a saddle of the wall's
    // energy: not unique, so the velocity is not a smooth function of the positions and
    // adaptive steps shrink (docs/wrinkles.md, "Locking").
    j["first_saddle_t"] = r.state.first_saddle_t;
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
        r.state.first_saddle_t, double(r.setup.wall->health().negative_pivots_max),
        !r.failed ? "" : " (the likely cause of this run's failure)",
        2.5 * std::sqrt(sc.thickness.value_or(0.0)) / 4.7, dx / ell);
    warnings.push_back(saddle_message);
  }
  return saddle_message;
}

} // namespace capsule::driver
