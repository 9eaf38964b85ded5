#include "analysis/wrinkles_report.h"

#include "mesh/element.h"

#include "analysis/run_files.h"
#include "analysis/wrinkles.h"
#include "io/output.h"
#include "mesh/mesh_source.h"
#include "mesh/quadratic_triangle.h"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace capsule::analysis
{
namespace
{
double mean(const std::vector<double>& v)
{
  double s = 0;
  for (double x : v)
    s += x;
  return v.empty() ? 0 : s / double(v.size());
}
double stdev(const std::vector<double>& v)
{
  const double m = mean(v);
  double s = 0;
  for (double x : v)
    s += (x - m) * (x - m);
  return v.empty() ? 0 : std::sqrt(s / double(v.size()));
}
} // namespace

nlohmann::json report_wrinkles(const std::string& dir, const std::vector<double>& times,
                               double window, std::ostream& out)
{
  namespace fs = std::filesystem;
  const fs::path d(dir);
  const nlohmann::json summary = read_run_summary(dir);
  const double ell = summary.value("radius", 1.0);
  const auto hist = read_history((d / "history.csv").string());
  // The columns the instants need (issue 36: a history without them ended in map::at).
  for (const auto& r : hist)
    for (const char* k : {"t", "theta_over_pi", "L1", "L2", "L3"})
      if (!r.count(k))
        throw std::runtime_error("'" + (d / "history.csv").string() + "' has no " + k
                                 + " column (or a row without it): not a capsule run's "
                                 "history (t, D12, theta_over_pi, L1, L2, L3, volume, area)");
  std::map<double, fs::path> frames;
  if (fs::is_directory(d / "profiles"))
    for (const auto& e : fs::directory_iterator(d / "profiles"))
    {
      const std::string n = e.path().filename().string();
      if (n.rfind("profile_yz_t", 0) == 0 && e.path().extension() == ".csv")
        frames[std::strtod(n.c_str() + 12, nullptr)] = e.path();
    }
  if (frames.empty())
    throw std::runtime_error("'" + (d / "profiles").string() + "' holds no profile_yz_t*.csv "
                             "(run with output.fields = true: profiles come with field frames)");
  // The noise floor from the run's reference mesh (rebuilt from its spec), else from the
  // t = 0 section.
  double floor = 0;
  std::string floor_source;
  try
  {
    const int order = mesh::element_named(summary.value("element", std::string("p1"))).order;
    const auto m = mesh::load_surface_mesh(summary.value("mesh", std::string()), ell, ".", order);
    // Six-node triangles: the section of their four flat sub-triangles (the profiles').
    floor = mesh_noise_floor(m.x, mesh::flat_triangles(m.triangles, order), ell);
    floor_source = "twice the peak-to-peak faceting of a section of the reference mesh by a "
                   "plane in general position";
  }
  catch (const std::exception&)
  {
    if (!frames.count(0.0))
      throw std::runtime_error("cannot rebuild the mesh '" + summary.value("mesh", std::string())
                               + "' and no t = 0 profile in '" + (d / "profiles").string()
                               + "': one of them gives the mesh's noise floor");
    floor = 2 * faceting_floor(read_profile_csv(frames.at(0.0).string()), ell);
    floor_source = "twice the peak-to-peak faceting of the t = 0 section";
  }

  nlohmann::json rep;
  rep["run"] = dir;
  for (const char* k : {"mesh", "model", "thickness", "Ca_s", "dx_over_ell", "scheme"})
    if (summary.contains(k))
      rep[k] = summary[k];
  rep["window_over_ell"] = window;
  rep["noise_floor_over_ell"] = floor / ell;
  rep["noise_floor_definition"] = floor_source;
  out << fmt::format("{}: {} {}, alpha = {}, Ca_s = {}; window |s/ell| <= {}, noise floor "
                     "{:.2e} ell (mesh faceting)\n",
                     dir, summary.value("mesh", std::string("?")),
                     summary.value("model", std::string("?")),
                     summary.contains("thickness") ? summary["thickness"].dump() : "-",
                     summary.value("Ca_s", 0.0), window, floor / ell);
  out << fmt::format("  {:>7} {:>9} {:>9} {:>9} {:>9} {:>6} {:>6}  {}\n", "t", "Theta/pi",
                     "lambda_w", "lambda_e", "A", "gaps", "pts/l", "");
  std::vector<double> le_all, lw_all, amps;
  std::vector<double> used;
  // Frames every output.fields_interval; Euler and Heun land near, not on, the frame
  // times: a requested time takes the nearest frame within half the interval (issue 20).
  double interval = INFINITY;
  for (auto a = frames.begin(), b = std::next(frames.begin()); b != frames.end(); ++a, ++b)
    interval = std::min(interval, b->first - a->first);
  const double reach = std::isfinite(interval) ? 0.5 * interval : 1e-3;
  for (double t : times)
  {
    auto it = frames.begin();
    for (auto k = frames.begin(); k != frames.end(); ++k)
      if (std::abs(k->first - t) < std::abs(it->first - t))
        it = k;
    if (std::abs(it->first - t) > reach + 1e-9)
      throw std::runtime_error(fmt::format(
          "no field frame at t = {} in '{}': the nearest is at t = {:g} (frames from {:g} to "
          "{:g}{}); give frame times",
          t, (d / "profiles").string(), it->first, frames.begin()->first, frames.rbegin()->first,
          std::isfinite(interval) ? fmt::format(", every ~{:.4g}", interval) : std::string()));
    const double tf = it->first;
    if (std::abs(tf - t) > 1e-9)
      out << fmt::format("  (t = {:g}: the frame at t = {:.6g})\n", t, tf);
    const auto* row = &hist.front();
    for (const auto& r : hist)
      if (std::abs(r.at("t") - tf) < std::abs(row->at("t") - tf))
        row = &r;
    const double th = row->at("theta_over_pi") * M_PI;
    const auto prof = section_profile(read_profile_csv(it->second.string()), row->at("L1"),
                                      row->at("L2"), row->at("L3"), th);
    const auto w = measure_wrinkles(prof, window * ell, floor);
    nlohmann::json ji{{"t", tf},
                      {"theta_over_pi", th / M_PI},
                      {"wrinkled", w.wrinkled},
                      {"lambda_w_over_ell", w.wavelength / ell},
                      {"lambda_w_std_over_ell", w.wavelength_std / ell},
                      {"lambda_e_over_ell", w.wavelength * std::cos(th) / ell},
                      {"amplitude_over_ell", w.amplitude / ell},
                      {"wavelengths", w.gaps.size()},
                      {"points_per_wavelength", w.points_per_wavelength},
                      {"maxima_s_over_ell", w.maxima},
                      {"minima_s_over_ell", w.minima}};
    if (!w.reason.empty())
      ji["note"] = w.reason;
    rep["instants"].push_back(ji);
    used.push_back(tf);
    if (w.wrinkled)
    {
      for (double g : w.gaps)
        lw_all.push_back(g / ell), le_all.push_back(g * std::cos(th) / ell);
      amps.push_back(w.amplitude / ell);
      out << fmt::format("  {:7.3f} {:9.4f} {:9.4f} {:9.4f} {:9.5f} {:6} {:6.1f}  {}\n", tf,
                         th / M_PI, w.wavelength / ell, w.wavelength * std::cos(th) / ell,
                         w.amplitude / ell, w.gaps.size(), w.points_per_wavelength, w.reason);
    }
    else
      out << fmt::format("  {:7.3f} {:9.4f} {:>9} {:>9} {:>9} {:>6} {:>6}  {}\n", tf, th / M_PI,
                         "-", "-", "-", 0, "-", w.reason);
  }
  nlohmann::json pooled{{"instants", used.size()},
                        {"wrinkled_instants", amps.size()},
                        {"wavelengths", le_all.size()}};
  if (!le_all.empty())
  {
    pooled["lambda_w_over_ell"] = mean(lw_all);
    pooled["lambda_w_std_over_ell"] = stdev(lw_all);
    pooled["lambda_e_over_ell"] = mean(le_all);
    pooled["lambda_e_std_over_ell"] = stdev(le_all);
    pooled["amplitude_over_ell"] = mean(amps);
    pooled["amplitude_std_over_ell"] = stdev(amps);
    out << fmt::format("  pooled over {} instants ({} wavelengths): lambda_e/ell = {:.4f} +- "
                       "{:.4f}, lambda_w/ell = {:.4f}, A/ell = {:.5f} +- {:.5f}\n",
                       amps.size(), le_all.size(), mean(le_all), stdev(le_all), mean(lw_all),
                       mean(amps), stdev(amps));
  }
  else
    out << "  no wrinkles at these instants (every extremum below the noise floor)\n";
  pooled["wrinkled"] = !le_all.empty() && amps.size() * 2 > used.size();
  rep["pooled"] = pooled;
  io::write_json_atomically((d / "wrinkles.json").string(), rep);
  return rep;
}

} // namespace capsule::analysis
