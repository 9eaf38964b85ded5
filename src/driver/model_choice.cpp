#include "driver/model_choice.h"

#include "shipped_data.h"
#include "wall/wall_factory.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>

namespace capsule::driver
{
namespace
{
nlohmann::json shipped(const char* text)
{
  if (!text || !*text)
    return nlohmann::json();
  return nlohmann::json::parse(text);
}
} // namespace

ModelChoice choose_wall(const io::Scene& sc)
{
  ModelChoice c;
  const double Ca_s = wall::wall_parameters(sc).Ca_s; // Eq. 17, from Ca_s or Ca_v / alpha
  if (sc.goal_quantity == "wrinkle_wavelength")
  {
    if (!sc.thickness)
      throw io::SceneError(fmt::format(
          "{}: goal.quantity = \"wrinkle_wavelength\" needs the shell, and the shell needs "
          "'capsule.thickness' (alpha = h / ell)", sc.file.empty() ? "scene" : sc.file));
    c.wall = "shell";
    c.reason = "goal.quantity = wrinkle_wavelength: wrinkles need the wall's bending "
               "resistance (a membrane buckles at the mesh scale)";
    return c;
  }
  // Buckling range of the Hooke membrane (measured, demos/plan/buckling_range).
  const nlohmann::json buck = shipped(analysis::shipped::membrane_buckling_json);
  double ca_l = NAN;
  std::string ca_l_source;
  if (buck.contains("hooke") && buck["hooke"].contains("Ca_sL"))
  {
    ca_l = buck["hooke"]["Ca_sL"].get<double>();
    ca_l_source = buck["hooke"].value("source", std::string("data/membrane_buckling.json"));
  }
  else
  {
    ca_l = 0.45; // Dupont et al. 2015, Sec. IV A: Ca_sL ~ 0.4-0.45, any law
    ca_l_source = "Dupont et al. 2015, Sec. IV A (not measured in this build)";
  }
  // A more viscous inside compresses the membrane where the lambda = 1 capsule is in
  // tension (Foessel et al. 2011): measured at Ca_s = 0.6 (P1 icosphere:1280, steady,
  // docs/viscosity_contrast/sweep.csv), the compressed area is 0 % at lambda = 1, 2 % at
  // 1.5, 15 % at 2, 38 % at 3, 58 % at 5 and 64 % at 10: from lambda = 1.5 on, the
  // lambda = 1 limit does not hold, and Ca_s is taken as below the buckling limit.
  const bool viscous_inside = sc.viscosity_ratio >= 1.5;
  if (viscous_inside && Ca_s >= ca_l)
  {
    ca_l = INFINITY;
    ca_l_source = fmt::format("flow.viscosity_ratio = {:g} >= 1.5: the membrane is compressed "
                              "at every Ca_s measured up to 0.6, 2 % of its area at lambda "
                              "1.5, 58 % at 5 (docs/viscosity_contrast.md; Foessel et al. "
                              "2011); the lambda = 1 limit does not apply", sc.viscosity_ratio);
  }
  if (Ca_s < ca_l)
  {
    if (sc.thickness)
    {
      c.wall = "shell";
      c.reason = std::isinf(ca_l)
                     ? fmt::format("Ca_s = {:g} with {}: a membrane has compressive tensions "
                                   "there and wrinkles at the mesh scale", Ca_s, ca_l_source)
                     : fmt::format("Ca_s = {:g} is below the Hooke membrane's buckling limit "
                                   "Ca_sL = {:g} ({}): a membrane has compressive tensions "
                                   "there and wrinkles at the mesh scale",
                                   Ca_s, ca_l, ca_l_source);
    }
    else
    {
      c.wall = "membrane";
      c.reason = std::isinf(ca_l)
                     ? fmt::format("Ca_s = {:g} with {}, where the shell is needed, but no "
                                   "capsule.thickness is given: the membrane (expect the "
                                   "compressive-tension warning)", Ca_s, ca_l_source)
                     : fmt::format("Ca_s = {:g} is below the Hooke membrane's buckling limit "
                                   "Ca_sL = {:g} ({}), where the shell is needed, but no "
                                   "capsule.thickness is given: the membrane (expect the "
                                   "compressive-tension warning)",
                                   Ca_s, ca_l, ca_l_source);
    }
    return c;
  }
  if (!sc.thickness)
  {
    c.wall = "membrane";
    c.reason = fmt::format("no capsule.thickness: a membrane (zero bending), and Ca_s = {:g} "
                           "is above the buckling limit Ca_sL = {:g}",
                           Ca_s, ca_l);
    return c;
  }
  const nlohmann::json be = shipped(analysis::shipped::bending_effect_json);
  const double A = be.value("A", 0.3853), b = be.value("b", 0.6082);
  const double alpha = *sc.thickness;
  c.bending_effect = A * alpha * alpha * std::pow(Ca_s, -b);
  const bool outside = be.contains("valid_range")
                       && (alpha > be["valid_range"]["alpha"][1].get<double>()
                           || Ca_s < be["valid_range"]["Ca_s"][0].get<double>()
                           || Ca_s > be["valid_range"]["Ca_s"][1].get<double>());
  const double tol = sc.goal_tolerance;
  if (c.bending_effect < tol / 3)
  {
    c.wall = "membrane";
    c.reason = fmt::format(
        "bending changes {} by ~{:.2g} (|D12_shell/D12_membrane - 1| = {:.3g} alpha^2 "
        "Ca_s^-{:.3g}, data/bending_effect.json{}), under goal.tolerance/3 = {:.2g}: the "
        "Hooke membrane with the same G_s",
        sc.goal_quantity, c.bending_effect, A, b,
        outside ? ", extrapolated beyond its measured range" : "", tol / 3);
  }
  else
  {
    c.wall = "shell";
    c.reason = fmt::format(
        "bending changes {} by ~{:.2g} (|D12_shell/D12_membrane - 1| = {:.3g} alpha^2 "
        "Ca_s^-{:.3g}, data/bending_effect.json{}), over goal.tolerance/3 = {:.2g}: the shell",
        sc.goal_quantity, c.bending_effect, A, b,
        outside ? ", extrapolated beyond its measured range" : "", tol / 3);
  }
  return c;
}

io::Scene resolve_wall(const io::Scene& sc, ModelChoice* choice)
{
  if (sc.wall != "auto")
    return sc;
  ModelChoice c = choose_wall(sc);
  io::Scene out = sc;
  out.wall = c.wall;
  if (c.wall == "membrane")
  {
    out.law = "hooke";
    if (out.Ca_v && out.thickness)
      out.Ca_s = wall::wall_parameters(out).Ca_s, out.Ca_v.reset();
  }
  if (choice)
    *choice = c;
  return out;
}

} // namespace capsule::driver
