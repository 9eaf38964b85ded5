#include "io/scene.h"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "io/toml_reader.h"

namespace capsule::io
{

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides)
{
  Scene s;
  toml::table root = parse_toml_file(path);
  std::string where = path.empty() ? "built-in defaults" : path;
  s.file = path;
  s.base_dir = path.empty() ? "." : std::filesystem::path(path).parent_path().string();
  if (s.base_dir.empty())
    s.base_dir = ".";
  for (const auto& ov : overrides)
    apply_override(root, ov);
  if (!overrides.empty())
    where += " (with --set)";

  TomlReader r{root, where, {}};
  const double inf = INFINITY;
  r.string("capsule.mesh", s.mesh);
  // Lengths are in units of the radius; far from 1 the areas and moduli overflow.
  r.number("capsule.radius", s.radius, 1e-6, 1e6, false);
  r.string("capsule.wall", s.wall);
  r.string("capsule.element", s.element);
  if (s.element != "p1" && s.element != "p2")
    r.fail("capsule.element", "= \"" + s.element + "\": expected \"p1\" (flat triangles) or "
                                                 "\"p2\" (curved six-node triangles)");
  if (s.wall != "membrane" && s.wall != "shell" && s.wall != "auto")
    r.fail("capsule.wall", "= \"" + s.wall + "\": expected \"membrane\", \"shell\" or \"auto\"");
  if (root.at_path("capsule.thickness").node())
  {
    double a = 0;
    r.number("capsule.thickness", a, 0, 0.5, true);
    s.thickness = a;
  }
  r.string("capsule.law", s.law);
  if (const toml::node* n = root.at_path("capsule.law_parameters").node())
  {
    if (!n->is_table())
      r.fail("capsule.law_parameters", "must be a table of numbers, e.g. { C = 1.0 }");
    for (const auto& [k, v] : *n->as_table())
    {
      std::string key = "capsule.law_parameters." + std::string(k.str());
      if (!v.is_number())
        r.fail(key, "must be a number");
      s.law_parameters[std::string(k.str())] = *v.value<double>();
      r.used.insert(key);
    }
  }
  r.string("flow.type", s.flow_type);
  if (s.flow_type != "shear" && s.flow_type != "planar_extension" && s.flow_type != "linear")
    r.fail("flow.type", "= \"" + s.flow_type
                            + "\": expected \"shear\", \"planar_extension\" or \"linear\"");
  if (const toml::node* n = r.find("flow.gradient"))
  {
    if (s.flow_type != "linear")
      r.fail("flow.gradient", "is only used with flow.type = \"linear\"");
    const toml::array* rows = n->as_array();
    const char* shape = "must be a 3x3 array of numbers, e.g. [[0, 1, 0], [0, 0, 0], [0, 0, 0]]";
    if (!rows || rows->size() != 3)
      r.fail("flow.gradient", shape);
    double m = 0;
    for (std::size_t i = 0; i < 3; ++i)
    {
      const toml::array* row = (*rows)[i].as_array();
      if (!row || row->size() != 3)
        r.fail("flow.gradient", shape);
      for (std::size_t j = 0; j < 3; ++j)
      {
        auto v = (*row)[j].value<double>();
        if (!v || !std::isfinite(*v))
          r.fail("flow.gradient", shape);
        s.gradient[3 * i + j] = *v;
        m = std::max(m, std::abs(*v));
      }
    }
    const double tr = s.gradient[0] + s.gradient[4] + s.gradient[8];
    if (m == 0)
      r.fail("flow.gradient", "is zero: no flow");
    if (std::abs(tr) > 1e-12 * m)
      r.fail("flow.gradient", "has trace " + std::to_string(tr)
                                  + ": an incompressible flow needs a traceless gradient");
  }
  else if (s.flow_type == "linear")
    r.fail("flow.type", "= \"linear\" needs 'flow.gradient' (3x3, traceless)");
  r.number("flow.Ca_s", s.Ca_s, 1e-6, 1e3, false);
  if (root.at_path("flow.Ca_v").node())
  {
    double cv = 0;
    r.number("flow.Ca_v", cv, 1e-9, 1e3, false);
    s.Ca_v = cv;
    if (root.at_path("flow.Ca_s").node())
      r.fail("flow.Ca_v", "and 'flow.Ca_s' are both given; give one (Ca_s = Ca_v / alpha, Eq. 17)");
    if (!s.thickness)
      r.fail("flow.Ca_v", "needs 'capsule.thickness' (alpha) to define Ca_s = Ca_v / alpha");
  }
  if (s.wall == "auto")
  {
    if (root.at_path("capsule.law").node() && s.law != "hooke")
      r.fail("capsule.law", "= \"" + s.law + "\" with capsule.wall = \"auto\": auto chooses "
             "between the Hooke membrane and the shell (a generalized Hooke material); set "
             "capsule.wall = \"membrane\" for another law");
    if (s.element == "p2")
      r.fail("capsule.element", "= \"p2\" with capsule.wall = \"auto\": the P2 shell is not done; "
                                "choose capsule.wall = \"membrane\"");
    if (root.at_path("capsule.shell_tying").node())
      r.string("capsule.shell_tying", s.shell_tying);
  }
  if (s.wall == "shell")
  {
    if (!s.thickness)
      r.fail("capsule.wall", "= \"shell\" needs 'capsule.thickness' (alpha = thickness / ell)");
    if (root.at_path("capsule.law").node() && s.law != "hooke")
      r.fail("capsule.law", "= \"" + s.law + "\" applies to the membrane wall; the shell wall is "
             "the generalized Hooke material of forms/shell/shell_kinematics.py");
    if (root.at_path("capsule.law_parameters").node())
      r.fail("capsule.law_parameters", "applies to the membrane wall only");
    if (s.element == "p2")
      r.fail("capsule.element", "= \"p2\" is available for the membrane wall only (the P2 "
                                "shell is not done; docs/accuracy.md)");
    r.string("capsule.shell_tying", s.shell_tying);
    r.number("capsule.shell_newton_rtol", s.shell_newton_rtol, 1e-14, 1e-1, false);
    if (s.shell_tying != "mitc3" && s.shell_tying != "duran_liberman")
      r.fail("capsule.shell_tying", "= \"" + s.shell_tying
                                        + "\": expected \"mitc3\" or \"duran_liberman\"");
  }
  else if (root.at_path("capsule.shell_tying").node())
    r.fail("capsule.shell_tying", "applies to capsule.wall = \"shell\" only");
  else if (root.at_path("capsule.shell_newton_rtol").node() && s.wall != "auto")
    r.fail("capsule.shell_newton_rtol", "applies to capsule.wall = \"shell\" only");
  if (s.wall == "auto" && root.at_path("capsule.shell_newton_rtol").node())
    r.number("capsule.shell_newton_rtol", s.shell_newton_rtol, 1e-14, 1e-1, false);
  // [goal] (issue 11): the quantity and relative tolerance the run is for, and when.
  if (const toml::node* g = root.at_path("goal").node())
  {
    if (!g->is_table())
      r.fail("goal", "must be a table: [goal] quantity = \"D12\", tolerance = 1e-3, at = \"steady\"");
    s.goal_given = true;
    r.string("goal.quantity", s.goal_quantity);
    const std::set<std::string> q{"D12", "theta_over_pi", "L1", "L2", "L3", "wrinkle_wavelength"};
    if (!q.count(s.goal_quantity))
      r.fail("goal.quantity", "= \"" + s.goal_quantity + "\": expected D12, theta_over_pi, L1, "
                              "L2, L3 or wrinkle_wavelength");
    r.number("goal.tolerance", s.goal_tolerance, 1e-6, 0.5, false);
    r.boolean("goal.plan", s.goal_plan);
    r.number("goal.safety", s.goal_safety, 0.01, 1.0, false);
    if (const toml::node* at = root.at_path("goal.at").node())
    {
      r.used.insert("goal.at");
      if (at->is_string() && *at->value<std::string>() == "steady")
        s.until_steady = true;
      else if (at->is_number())
      {
        const double t = *at->value<double>();
        if (!(t > 0 && t <= 1e6))
          r.fail("goal.at", "must be \"steady\" or a time in (0, 1e6]");
        if (root.at_path("time.t_end").node())
          r.fail("goal.at", "and time.t_end are both given; give one");
        s.t_end = t;
      }
      else
        r.fail("goal.at", "must be \"steady\" or a time (a number)");
    }
  }
  r.number("time.t_max", s.t_max, 1e-6, 1e6, false);
  if (const toml::node* te = root.at_path("time.t_end").node(); te && te->is_string())
  {
    r.used.insert("time.t_end");
    if (*te->value<std::string>() != "steady")
      r.fail("time.t_end", "= \"" + *te->value<std::string>()
                               + "\": expected a time (a number) or \"steady\"");
    s.until_steady = true;
  }
  else
    r.number("time.t_end", s.t_end, 1e-6, 1e6, false);
  if (s.until_steady)
  {
    // Until steady: stop.steady_tolerance (default a tenth of the goal's tolerance, so
    // that the settling error stays well inside it), bounded by time.t_max.
    if (!root.at_path("time.t_end").node() || root.at_path("time.t_end").node()->is_string())
      s.t_end = s.t_max;
    if (!root.at_path("stop.steady_tolerance").node())
      s.steady_tolerance = s.goal_tolerance / 10;
  }
  r.number("time.max_steps", s.max_steps, 1, 1e12, false);
  if (root.at_path("time.dt").node())
  {
    double dt = 0;
    r.number("time.dt", dt, 0, s.t_end, true);
    if (s.t_end / dt > s.max_steps)
    {
      std::ostringstream m;
      m << "= " << dt << " makes " << s.t_end / dt << " steps to t_end = " << s.t_end
        << ", more than time.max_steps = " << s.max_steps << " (raise it if you mean it)";
      r.fail("time.dt", m.str());
    }
    s.dt = dt;
  }
  r.string("time.scheme", s.scheme);
  if (s.scheme != "euler" && s.scheme != "heun" && s.scheme != "rkc")
    r.fail("time.scheme",
           "= \"" + s.scheme + "\" is not a known scheme (available: euler, heun, rkc)");
  if (root.at_path("time.tolerance").node() && s.scheme != "rkc")
    r.fail("time.tolerance", "is used by time.scheme = \"rkc\" only (euler and heun take "
                             "a fixed time.dt)");
  if (root.at_path("time.tolerance").node() && s.dt)
    r.fail("time.tolerance", "and 'time.dt' are both given: a fixed dt has no error control");
  // Below 1e-8 ell per unit time the steps approach round-off of the positions.
  r.number("time.tolerance", s.tolerance, 1e-8, 1e6, false);
  r.integer("time.spectral_refresh", s.spectral_refresh, 1, 1000000);
  r.integer("time.max_stages", s.max_stages, 2, 1000);
  if (root.at_path("time.stages").node())
  {
    if (s.scheme != "rkc" || !s.dt)
      r.fail("time.stages", "fixes the stage count of time.scheme = \"rkc\" and needs a fixed "
                            "time.dt (stability studies); leave it unset otherwise");
    r.integer("time.stages", s.stages, 2, 1000);
  }
  // Six-node triangles: splitting until 1.5 piece diameters is as accurate as 2 and
  // 1.65x cheaper (bench/stokeslet_p1_p2: 6.1e-6 vs 6.1e-6 on P2 icosphere:1280; 1.0
  // doubles the error).
  if (s.element == "p2")
    s.near_factor = 1.5;
  r.number("fluid.near_factor", s.near_factor, 0.5, 100, false);
  r.integer("fluid.singular_points", s.singular_points, 1, 64);
  // Six-node triangles: Dunavant's 6 points (degree 4, the P2 load times the curved
  // area element) unless the scene says otherwise (bench/stokeslet_p1_p2).
  if (s.element == "p2")
    s.far_rule = "dunavant6";
  r.string("fluid.far_rule", s.far_rule);
  if (s.far_rule != "vertex" && s.far_rule != "centroid" && s.far_rule != "dunavant3"
      && s.far_rule != "dunavant6" && s.far_rule != "dunavant7")
    r.fail("fluid.far_rule", "= \"" + s.far_rule
                                 + "\" is not a known rule (available: vertex, centroid, "
                                   "dunavant3, dunavant6, dunavant7)");
  if (s.element == "p2" && s.far_rule == "vertex")
    r.fail("fluid.far_rule", "= \"vertex\" has no six-node counterpart (the P2 vertex "
                             "weights int N_k dS vanish): use dunavant6 or dunavant7");
  r.number("fluid.correction_factor", s.correction_factor, 1, 100, false);
  r.string("output.dir", s.out_dir);
  r.boolean("output.fields", s.fields);
  if (root.at_path("output.fields_interval").node())
  {
    double fi = 0;
    r.number("output.fields_interval", fi, 0, inf, true);
    s.fields_interval = fi;
  }
  if (root.at_path("output.checkpoint_interval").node())
  {
    double ci = 0;
    r.number("output.checkpoint_interval", ci, 0, inf, true);
    s.checkpoint_interval = ci;
  }
  r.number("output.checkpoint_minutes", s.checkpoint_minutes, 0, 1e6, false);
  r.number("stop.max_volume_change", s.max_volume_change, 0, 1, true);
  r.number("stop.max_area_ratio", s.max_area_ratio, 1, inf, true);
  if (root.at_path("stop.steady_tolerance").node())
  {
    double st = 0;
    r.number("stop.steady_tolerance", st, 1e-12, 1, false);
    s.steady_tolerance = st;
  }
  r.number("stop.steady_window", s.steady_window, 0, 1e6, true);
  if (s.until_steady && !(s.t_end > s.steady_window))
  {
    // The steady stop judges the last stop.steady_window of flow time: a run that ends
    // before one window has passed can never be steady (issue 20: it reported ok).
    const bool t_max = !root.at_path("time.t_end").node() || root.at_path("time.t_end").node()->is_string();
    r.fail(t_max ? "time.t_max" : "time.t_end",
           fmt::format("= {:g} is not beyond stop.steady_window = {:g}: a run until steady "
                       "judges the last window of flow time, so it could never settle; give "
                       "a bound of several windows (the default time.t_max is 30)",
                       s.t_end, s.steady_window));
  }

  r.reject_unknown("capsule run --help");
  s.given = r.used;
  s.overrides = overrides;
  return s;
}

std::map<std::string, std::string> scene_settings(const Scene& s)
{
  auto num = [](double v) { return fmt::format("{}", v); };
  auto opt = [&](const std::optional<double>& v) { return v ? num(*v) : std::string("unset"); };
  std::map<std::string, std::string> m{
      {"capsule.mesh", s.mesh},
      {"capsule.radius", num(s.radius)},
      {"capsule.wall", s.wall},
      {"capsule.thickness", opt(s.thickness)},
      {"capsule.element", s.element},
      {"capsule.shell_tying", s.wall == "shell" ? s.shell_tying : std::string("unset")},
      {"capsule.shell_newton_rtol", s.wall == "shell" ? num(s.shell_newton_rtol) : std::string("unset")},
      {"capsule.law", s.law},
      {"flow.type", s.flow_type},
      {"flow.Ca_s", num(s.Ca_s)},
      {"flow.Ca_v", opt(s.Ca_v)},
      {"time.t_end", num(s.t_end)},
      {"time.max_steps", num(s.max_steps)},
      {"time.dt", opt(s.dt)},
      {"time.scheme", s.scheme},
      {"time.tolerance", num(s.tolerance)},
      {"time.spectral_refresh", std::to_string(s.spectral_refresh)},
      {"time.max_stages", std::to_string(s.max_stages)},
      {"time.stages", std::to_string(s.stages)},
      {"fluid.near_factor", num(s.near_factor)},
      {"fluid.singular_points", std::to_string(s.singular_points)},
      {"fluid.far_rule", s.far_rule},
      {"fluid.correction_factor", num(s.correction_factor)},
      {"output.fields", s.fields ? "true" : "false"},
      {"output.fields_interval", opt(s.fields_interval)},
      {"stop.max_volume_change", num(s.max_volume_change)},
      {"stop.max_area_ratio", num(s.max_area_ratio)},
      {"stop.steady_tolerance", opt(s.steady_tolerance)},
      {"stop.steady_window", num(s.steady_window)},
      {"goal.quantity", s.goal_given ? s.goal_quantity : std::string("unset")},
      {"goal.tolerance", s.goal_given ? num(s.goal_tolerance) : std::string("unset")},
      {"goal.until_steady", s.until_steady ? "true" : "false"},
      {"goal.plan", s.goal_given && s.goal_plan ? "true" : "false"},
      {"goal.safety", num(s.goal_safety)},
      {"time.t_max", num(s.t_max)}};
  std::string g;
  for (double v : s.gradient)
  {
    if (!g.empty())
      g += ',';
    g += num(v);
  }
  m["flow.gradient"] = g;
  for (const auto& [k, v] : s.law_parameters)
    m["capsule.law_parameters." + k] = num(v);
  return m;
}

std::string scene_keys_help()
{
  return R"(Scene keys (TOML; --set section.key=value overrides any of them):
  capsule.mesh            "icosphere:N_E" (N_E = 320, 1280, 5120, 20480, ...),
                          "octasphere:N_E" (512, 2048, 8192, ...), or a gmsh
                          .geo/.msh path relative to the scene     [icosphere:1280]
  capsule.radius          radius ell of the sphere meshes (length unit;
                          1e-6 .. 1e6)                                     [1]
  capsule.wall            membrane | shell (Reissner-Mindlin MITC3) | auto:
                          the shell when goal.quantity is the wrinkles, when
                          Ca_s is below the law's measured buckling limit, or
                          when bending changes D12 by more than goal.tolerance/3
                          (measured relation, docs/plan.md); else the Hooke
                          membrane                                    [membrane]
  capsule.thickness       alpha = wall thickness / ell (needed by shell, Ca_v)
  capsule.element         p1: flat 3-node triangles, P1 load | p2: curved
                          6-node triangles (mid-edge nodes on the sphere or,
                          for a .geo, on gmsh's surface), P2 load and P2
                          Stokeslet; membrane wall only; docs/accuracy.md [p1]
  capsule.shell_newton_rtol  the shell's Newton (Eq. 24b) stops at |r| <=
                          rtol |r_0| (1e-14 .. 0.1)                        [1e-5]
  capsule.shell_tying     shell transverse-shear element: mitc3 (P1 directors,
                          tying at edge midpoints) | duran_liberman (P2
                          directors, edge-moment tying; ~4x the rotation
                          unknowns, locking free; docs/wrinkles.md)       [mitc3]
  capsule.law             membrane law, see 'capsule laws'                 [hooke]
  capsule.law_parameters  table of the law's constants, e.g. { C = 1.0 }
  flow.type               shear: u = gamma_dot (y, 0, 0), rate gamma_dot (Eq. 1) |
                          planar_extension: u = eps_dot (x, -y, 0), rate eps_dot |
                          linear: u = L x, L = flow.gradient in units of the
                          rate (rate 1)                                   [shear]
  flow.gradient           3x3 traceless L for flow.type = "linear", row major,
                          e.g. [[0, 1, 0], [0, 0, 0], [0, 0, 0]] (= shear)
  flow.Ca_s               surface capillary number mu rate ell / G_s (Eq. 17)
                          with the rate of flow.type; times are in 1/rate;
                          1e-6 .. 1e3                                      [0.6]
  flow.Ca_v               bulk capillary number mu rate / G (Eq. 16), instead
                          of Ca_s: Ca_s = Ca_v / alpha (Eq. 17)
  time.t_end              end time, in 1/gamma_dot (1e-6 .. 1e6), or "steady":
                          until steady (stop.steady_tolerance, default
                          goal.tolerance/10), at most time.t_max            [4]
  time.t_max              bound of a run until steady                      [30]
  time.max_steps          refuse runs of more time steps than this        [1e7]
  time.dt                 time step; unset: euler/heun take half the measured
                          Eq. 19 bound, 0.5 * 0.36 dx Ca_s / (ell (1 + Ca_s)),
                          or less if the wall's estimated spectral radius rho
                          asks for it (stiff laws); rkc chooses dt by error
                          control. Given: fixed (rkc: stages from rho)
  time.scheme             euler (explicit Euler, Eq. 15) | heun (2nd order,
                          two evaluations per step) | rkc (2nd-order Runge-
                          Kutta-Chebyshev: s stages, stable for dt rho <=
                          0.65 s^2, s chosen from rho, dt from the error)  [euler]
  time.tolerance          rkc: allowed local error in any node position per
                          unit time (in ell; ~ global error at t = 1)     [1e-4]
  time.spectral_refresh   rkc: steps between spectral radius estimates      [25]
  time.max_stages         rkc: largest stage count                         [200]
  time.stages             rkc with time.dt: fixed stage count (stability maps)
  fluid.near_factor       accurate quadrature within this many element
                          diameters of the target                [2; p2: 1.5]
  fluid.singular_points   Gauss points on elements touching the target      [8]
  fluid.far_rule          cheap rule beyond the correction radius: vertex |
                          centroid | dunavant3 | dunavant6 | dunavant7
                          (docs/speed.md)     [dunavant3; p2: dunavant6]
                          (vertex and centroid are degree-1, speed-only rules:
                          first order at best, 4e-3 error at 1280; not for results)
  fluid.correction_factor accurate rule within this many element diameters
                          of the target, far_rule beyond                   [2]
  output.dir              output directory (--out overrides it)            [out]
  output.fields           write fields.xdmf/.h5 for ParaView                [true]
  output.fields_interval  time between field frames                  [t_end/40]
  output.checkpoint_interval  a checkpoint (DIR/checkpoint/) every this much
                          flow time; resume with --resume           [unset]
  output.checkpoint_minutes   and every this many minutes of wall-clock time
                          (0: none by the clock); also on SIGINT/SIGTERM  [10]
  stop.max_volume_change  stop as unstable beyond this relative volume change [0.05]
  stop.max_area_ratio     stop as unstable beyond this area / initial area  [4]
  stop.steady_tolerance   stop before t_end once steady: over the last
                          stop.steady_window the range of D12 is below this
                          times D12 and that of Theta below this times pi [unset]
  stop.steady_window      flow time over which steadiness is judged          [2]
  goal.quantity           what the run is for: D12 | theta_over_pi | L1 | L2 |
                          L3 | wrinkle_wavelength (used by capsule.wall =
                          "auto" and by the plan)                         [D12]
  goal.tolerance          relative error wanted in it                    [1e-2]
  goal.at                 "steady" (= time.t_end = "steady") or a time
  goal.plan               with a [goal], capsule run first runs capsule plan
                          (pilot runs on coarse meshes, ~1 min) and runs the
                          setting it picks; capsule.mesh, capsule.element,
                          time.scheme/tolerance/dt given by you are kept;
                          false: the mesh and scheme are yours        [true]
  goal.safety             the plan picks the cheapest setting predicted
                          within goal.safety x goal.tolerance (0.01-1)     [1]
)";
}

} // namespace capsule::io
