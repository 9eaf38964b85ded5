#include "analysis/characterize.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <sstream>

namespace capsule::analysis
{
namespace
{
/// The thickness above which the wrinkle study found no wrinkles at any Ca_s it ran
/// (docs/wrinkles.md, Fig. 10: none above the floor at alpha = 0.05 for Ca_s = 0.07,
/// 0.1 and 0.2).
constexpr double kAlphaNoWrinkles = 0.05;
} // namespace

Range parse_range(const std::string& text, const std::string& name)
{
  auto num = [&](const std::string& t)
  {
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != 0 || !std::isfinite(v))
      throw std::invalid_argument(name + " = '" + text + "': not a number (give x or lo:hi)");
    if (!(v > 0))
      throw std::invalid_argument(name + " = '" + text + "': must be positive");
    return v;
  };
  const auto k = text.find(':');
  if (k == std::string::npos)
  {
    const double v = num(text);
    return {v, v, v};
  }
  const double lo = num(text.substr(0, k)), hi = num(text.substr(k + 1));
  if (lo > hi)
    throw std::invalid_argument(name + " = '" + text + "': lo > hi");
  return {0.5 * (lo + hi), lo, hi};
}

D12Curve parse_d12_curve(const std::string& text)
{
  D12Curve c;
  std::stringstream in(text);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> cols;
  {
    std::stringstream h(line);
    for (std::string x; std::getline(h, x, ',');)
      cols.push_back(x);
  }
  const auto ic = std::find(cols.begin(), cols.end(), "Ca_s") - cols.begin();
  const auto id = std::find(cols.begin(), cols.end(), "D12") - cols.begin();
  const auto im = std::find(cols.begin(), cols.end(), "mesh") - cols.begin();
  const auto ia = std::find(cols.begin(), cols.end(), "alpha") - cols.begin();
  if (ic == long(cols.size()) || id == long(cols.size()))
    throw std::runtime_error("D12 curve: no Ca_s and D12 columns");
  while (std::getline(in, line))
  {
    std::vector<std::string> v;
    std::stringstream r(line);
    for (std::string x; std::getline(r, x, ',');)
      v.push_back(x);
    if (v.size() != cols.size())
      continue;
    c.Ca_s.push_back(std::stod(v[ic]));
    c.D12.push_back(std::stod(v[id]));
    if (c.description.empty() && im < long(v.size()) && ia < long(v.size()))
      c.description = "shell alpha = " + v[ia] + " on " + v[im];
  }
  for (std::size_t k = 1; k < c.D12.size(); ++k)
    if (!(c.D12[k] > c.D12[k - 1] && c.Ca_s[k] > c.Ca_s[k - 1]))
      throw std::runtime_error("D12 curve: not increasing at Ca_s = " + std::to_string(c.Ca_s[k]));
  return c;
}

double ca_s_from_d12(const D12Curve& c, double d, std::string* note)
{
  if (c.D12.empty() && d > 0.1)
    throw std::out_of_range(fmt::format(
        "D12 = {:.4g} is beyond the small-deformation range of Eq. 29 (D12 <= 0.1), and this "
        "build ships no D12(Ca_s) curve (data/d12_curve.csv)", d));
  if (c.D12.empty() || d < c.D12.front())
  {
    if (note)
      *note = c.D12.empty()
                  ? "no D12 curve shipped: Ca_s from Eq. 29, D12 = (25/12) Ca_s"
                  : fmt::format("D12 = {:.4g} is below the curve's first point ({:.4g} at Ca_s = "
                                "{:g}): Ca_s from Eq. 29, D12 = (25/12) Ca_s (small deformation)",
                                d, c.D12.front(), c.Ca_s.front());
    return 12.0 / 25.0 * d;
  }
  if (d > c.D12.back())
    throw std::out_of_range(fmt::format(
        "D12 = {:.4g} is beyond the steady D12(Ca_s) curve, which covers D12 {:.4g} to {:.4g} "
        "(Ca_s {:g} to {:g}; {}): a capsule this deformed is outside what the curve was "
        "computed for",
        d, c.D12.front(), c.D12.back(), c.Ca_s.front(), c.Ca_s.back(), c.description));
  std::size_t k = 1;
  while (k + 1 < c.D12.size() && c.D12[k] < d)
    ++k;
  const double f = (d - c.D12[k - 1]) / (c.D12[k] - c.D12[k - 1]);
  return c.Ca_s[k - 1] + f * (c.Ca_s[k] - c.Ca_s[k - 1]);
}

WavelengthLaw eq28_law()
{
  WavelengthLaw w;
  w.name = "eq28: lambda_e/ell = 2.5 sqrt(alpha) (Dupont et al. 2015, Eq. 28)";
  w.c = 2.5, w.c_se = 0, w.p = 0.5, w.alpha_min = 0.0025, w.alpha_max = 0.02;
  return w;
}

nlohmann::json characterize(const CharacterizeInput& in, const D12Curve& curve,
                            const std::optional<WavelengthLaw>& law)
{
  if (in.poisson.lo <= -1 || in.poisson.hi > 0.5)
    throw std::invalid_argument(fmt::format("--poisson {}: a Poisson ratio is in (-1, 0.5]",
                                            in.poisson.value));
  if (in.L1 && in.L2 && in.L1->value < in.L2->value)
    throw std::invalid_argument(fmt::format("--axes: L1 = {:g} < L2 = {:g}; give the long "
                                            "axis first", in.L1->value, in.L2->value));
  if (in.D12 && in.D12->hi >= 1)
    throw std::invalid_argument("--D12 must be below 1 (D12 = (L1 - L2)/(L1 + L2))");
  // The D12 range the input spans, checked against the curve by its own ends, before
  // anything is evaluated (issue 20: "D12 = 0.42 is beyond the curve" for --D12
  // 0.39:0.45, a midpoint the user never gave; --axes 1,1 gave Ca_s = 0, G_s = inf).
  if (!in.G_s && (in.D12 || (in.L1 && in.L2)))
  {
    std::string given;
    double dlo = 0, dhi = 0;
    if (in.D12)
    {
      dlo = in.D12->lo, dhi = in.D12->hi;
      given = in.D12->lo == in.D12->hi ? fmt::format("--D12 {:g}", dhi)
                                       : fmt::format("--D12 {:g}:{:g}", dlo, dhi);
    }
    else
    {
      dlo = (in.L1->lo - in.L2->hi) / (in.L1->lo + in.L2->hi);
      dhi = (in.L1->hi - in.L2->lo) / (in.L1->hi + in.L2->lo);
      given = fmt::format("--axes (D12 = (L1 - L2)/(L1 + L2) from {:.4g} to {:.4g})", dlo, dhi);
      if (!(dlo > 0))
        throw std::invalid_argument(
            given + ": L1 = L2 somewhere in the range is an undeformed capsule (D12 = 0), which "
                    "any G_s explains: no finite G_s follows; measure a deformed capsule (L1 > L2)");
    }
    if (!curve.D12.empty() && dhi > curve.D12.back())
      throw std::invalid_argument(fmt::format(
          "{}: {} is beyond the steady D12(Ca_s) curve, which covers D12 {:.4g} to {:.4g} (Ca_s "
          "{:g} to {:g}; {}): a capsule this deformed is outside what the curve was computed for",
          given, dlo == dhi ? fmt::format("D12 = {:.4g}", dhi)
                            : fmt::format("its upper end D12 = {:.4g}", dhi),
          curve.D12.front(), curve.D12.back(), curve.Ca_s.front(), curve.Ca_s.back(),
          curve.description));
    if (curve.D12.empty() && dhi > 0.1)
      throw std::invalid_argument(fmt::format(
          "{}: D12 = {:.4g} is beyond the small-deformation range of Eq. 29 (D12 <= 0.1), and "
          "this build ships no D12(Ca_s) curve (data/d12_curve.csv)", given, dhi));
  }
  // Every output is monotone in each input: the range is the min/max over the corners
  // of the input box (and of the fit's c +- its standard error); the value is the one
  // at the central inputs.
  struct Dim
  {
    double v, lo, hi;
  };
  std::vector<Dim> dims;
  auto add = [&](const Range& r) { dims.push_back({r.value, r.lo, r.hi}); };
  add(in.radius), add(in.viscosity), add(in.shear_rate);
  const bool from_gs = in.G_s.has_value();
  if (from_gs)
    add(*in.G_s);
  else if (in.D12)
    add(*in.D12);
  else if (in.L1 && in.L2)
    add(*in.L1), add(*in.L2);
  else
    throw std::invalid_argument("give --D12 D or --axes L1,L2 (or --Gs G_s)");
  const bool wl = in.wavelength.has_value();
  if (wl)
  {
    if (!law)
      throw std::invalid_argument("--wavelength needs a wavelength law (--wavelength-law)");
    add(*in.wavelength);
    add({law->c, law->c - law->c_se, law->c + law->c_se});
  }
  add(in.poisson);
  std::vector<std::string> notes;
  auto eval = [&](const std::vector<double>& x, std::map<std::string, double>& o)
  {
    std::size_t k = 0;
    const double ell = x[k++], mu = x[k++], rate = x[k++];
    double Gs = 0, Ca = 0;
    if (from_gs)
    {
      Gs = x[k++];
      Ca = mu * rate * ell / Gs;
    }
    else
    {
      double d = 0;
      if (in.D12)
        d = x[k++];
      else
      {
        const double a = x[k++], b = x[k++];
        d = (a - b) / (a + b);
      }
      std::string note;
      Ca = ca_s_from_d12(curve, d, &note);
      if (!note.empty() && std::find(notes.begin(), notes.end(), note) == notes.end())
        notes.push_back(note);
      Gs = mu * rate * ell / Ca; // Eq. 17
    }
    o["Ca_s"] = Ca, o["G_s"] = Gs;
    if (wl)
    {
      const double lam = x[k++], c = x[k++];
      const double alpha = std::pow(lam / (c * ell), 1 / law->p);
      const double h = alpha * ell;
      const double nu = x[k++];
      const double G = Gs / h;                  // G_s = G h
      const double E = 2 * G * (1 + nu);        // isotropic
      const double Mb = E * h * h * h / (12 * (1 - nu * nu)); // Eq. 13
      o["alpha"] = alpha, o["thickness"] = h, o["G"] = G, o["E"] = E, o["bending_modulus"] = Mb;
    }
  };
  std::vector<double> x0;
  for (const auto& d : dims)
    x0.push_back(d.v);
  std::map<std::string, double> val, lo, hi;
  try
  {
    eval(x0, val);
  }
  catch (const std::out_of_range& e)
  {
    throw std::invalid_argument(std::string(e.what()));
  }
  lo = hi = val;
  const std::size_t n = dims.size();
  for (std::size_t mask = 0; mask < (std::size_t(1) << n); ++mask)
  {
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i)
      x[i] = (mask >> i) & 1 ? dims[i].hi : dims[i].lo;
    std::map<std::string, double> o;
    try
    {
      eval(x, o);
    }
    catch (const std::out_of_range& e)
    {
      throw std::invalid_argument(std::string(e.what()));
    }
    for (const auto& [k, v] : o)
      lo[k] = std::min(lo[k], v), hi[k] = std::max(hi[k], v);
  }
  // No answer that is not a finite positive number, none outside the model.
  for (const auto& [k, v] : val)
    for (double x : {v, lo[k], hi[k]})
      if (!std::isfinite(x) || !(x > 0))
        throw std::invalid_argument(fmt::format(
            "{} = {:g} for these inputs (over their ranges {:g} to {:g}): no finite answer; "
            "check the units and magnitudes of --radius, --viscosity, --shear-rate, --Gs and "
            "--wavelength (SI)",
            k, x, lo[k], hi[k]));
  if (wl && hi["alpha"] >= 1)
    throw std::invalid_argument(fmt::format(
        "--wavelength: a wall of thickness h = {:.3g} m to {:.3g} m for a capsule of radius "
        "{:.3g} m (alpha = h/ell up to {:.3g}): a wall thicker than the capsule has no "
        "meaning; is the wavelength in metres?",
        lo["thickness"], hi["thickness"], in.radius.value, hi["alpha"]));
  if (wl && hi["alpha"] > kAlphaNoWrinkles)
    throw std::invalid_argument(fmt::format(
        "--wavelength: alpha = h/ell up to {:.3g} (h up to {:.3g} m): walls that thick do not "
        "wrinkle in this model (docs/wrinkles.md: no wrinkles at alpha = {:g} for Ca_s = 0.07 "
        "to 0.2; the paper: none for alpha >= 0.02 at Ca_s = 0.1), so this wavelength is not a "
        "wrinkle wavelength of a thin-shell capsule",
        hi["alpha"], hi["thickness"], kAlphaNoWrinkles));
  const std::map<std::string, std::string> units{
      {"Ca_s", "1"}, {"G_s", "N/m"}, {"alpha", "1"}, {"thickness", "m"},
      {"G", "Pa"},   {"E", "Pa"},    {"bending_modulus", "N m"}};
  nlohmann::json j;
  for (const auto& [k, v] : val)
    j[k] = {{"value", v}, {"lo", lo[k]}, {"hi", hi[k]}, {"unit", units.at(k)}};
  j["D12_curve"] = curve.D12.empty() ? "none (Eq. 29)" : curve.description;
  if (wl)
  {
    j["wavelength_law"] = law->name;
    if (val["alpha"] < law->alpha_min || val["alpha"] > law->alpha_max
        || lo["alpha"] < law->alpha_min || hi["alpha"] > law->alpha_max)
      notes.push_back(fmt::format("alpha = {:.3g} ({:.3g} to {:.3g}) is outside the range "
                                  "the wavelength law was fitted to ({:g} to {:g}): "
                                  "extrapolated",
                                  val["alpha"], lo["alpha"], hi["alpha"], law->alpha_min,
                                  law->alpha_max));
  }
  j["notes"] = notes;
  return j;
}

} // namespace capsule::analysis
